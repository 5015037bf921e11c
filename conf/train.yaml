# python -m sketchpatch.train style=<name> loss=<set> [experiment=smoke] [key=value ...]
defaults:
  - style: hatched
  - plain: strokes
  - pairing: default
  - loss: full
  - order: bfs
  - net: paper
  - model: st
  - data: default
  - trainer: cpu
  - logger: tensorboard
  - callbacks: default
  - paths: default
  - _self_
  - experiment: null

task: train
seed: 0
# resume: path of a checkpoint written by an earlier run (same step count and schedule)
ckpt_path: null
# after training, stylize the built-in sample sketches with the new checkpoint (PNG + GIF)
preview:
  enabled: true
  gif: false

hydra:
  callbacks:             # config and path checks before the run folder is made (cli.py)
    preflight:
      _target_: sketchpatch.app.cli.Preflight
  run:
    dir: outputs/train/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: multirun/train/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}_${hydra.job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [experiment, ckpt_path, paths.cache_dir, paths.output_dir, style.styled,
                       style.plain, style.font, plain.font, plain.images]
