# Pairing stage for unpaired styles (paper Sec. 3.6): a patch CycleGAN between the styled
# patches (domain A) and the plain domain (B), then every styled patch through G_ab.
# Paper recipe: 50 epochs constant + 50 linear decay at batch 32 (hours on a GPU; on a CPU
# use fewer epochs or pairing.trainer.max_steps). Each stage is cached in paths.cache_dir.
defaults:
  - /cyclegan@model: default
  - _self_

method: cyclegan         # cyclegan (paper) | centerline (no CycleGAN: conf/pairing/centerline.yaml)
force: false             # true: rerun width, mining, CycleGAN and pairing stages
batch_size: 32
flip: true               # random flips of both domains' patches
checkpoint_every_n_steps: 1000  # last.ckpt of the stage also every N optimiser steps
num_workers: ${data.num_workers}
model:                   # the CycleGAN block (conf/cyclegan/default.yaml) plus:
  _target_: sketchpatch.models.cyclegan.PatchCycleGAN
  schedule: {n_constant: 50, n_decay: 50, unit: epoch}   # unit: step to count in batches
  patch_size: ${data.mining.patch_size}
  log_images_every_n_steps: 200
  compile: false
# merged over the top-level trainer (accelerator, precision, ... are shared)
trainer:
  max_epochs: 100
infer:                   # styled -> plain translation of every styled patch
  batch_size: 256
  precision: auto       # auto (bf16 where native: AMX / AVX-512 BF16 CPU, bf16 GPU) | bf16 | 32
  clean: 0.3             # generated plain ink below this becomes paper (faint smudges)
