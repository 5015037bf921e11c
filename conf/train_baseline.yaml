# python -m sketchpatch.train_baseline baseline=fscg|pbcg style=<name> [key=value ...]
# Everything of train.yaml (style, plain, pairing, data, trainer, logger, paths, experiment)
# plus the baseline to train and the full-sketch CycleGAN's settings.
defaults:
  - train
  - cyclegan@fscg.model: default
  - _self_

task: train_baseline
baseline: fscg           # fscg: full-sketch CycleGAN | pbcg: patch CycleGAN (pairing.* settings)

fscg:                    # paper Sec. 4.2: whole glyphs rotated in 1 degree steps (~13k images)
  resolution: 256        # training side in px; sketches are resized to it and back
  rotation_step: 1.0     # degrees between rotated copies (36 glyphs x 360 = 12,960 images)
  fill: 0.8              # share of the image side spanned by the ink box
  glyph_canvas: null     # procedural styles: px per drawn glyph (null: 28 stroke widths)
  flip: false            # glyphs flipped are other shapes
  batch_size: 1          # CycleGAN's batch for whole images
  num_workers: ${data.num_workers}
  model:                 # the CycleGAN block (conf/cyclegan/default.yaml) plus:
    _target_: sketchpatch.models.fscg.FullSketchCycleGAN
    # the paper gives no length; CycleGAN's constant + linear decay, in epochs of ~13k images
    schedule: {n_constant: 5, n_decay: 5, unit: epoch}
    resolution: ${fscg.resolution}
    fill: ${fscg.fill}
    log_images_every_n_steps: 500
  trainer:               # merged over the top-level trainer
    max_epochs: 10
    max_steps: -1        # optimiser steps (G and D both count: 2 per batch); -1 = epochs

preview:
  enabled: false

hydra:
  run:
    dir: outputs/train_baseline/${baseline}/${now:%Y-%m-%d}/${now:%H-%M-%S}
