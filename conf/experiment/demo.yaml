# @package _global_
# A small ST network that learns a built-in style on a 2-core CPU in a few minutes (make demo).
defaults:
  - override /net: demo
style:
  size: 384
model:
  schedule: {n_constant: 3000, n_decay: 1000, unit: step}
  log_images_every_n_steps: 50
data:
  batch_size: 32
  mining: {rotation_step: 15.0, stride: 12}
trainer:
  max_epochs: 1000
  max_steps: 4000         # optimiser steps: G and D each count, so 2000 batches
  log_every_n_steps: 10
callbacks:
  periodic_checkpoint: {every_n_epochs: 1000}
preview:
  enabled: false
# unpaired styles (style=unpaired / typeface): a CPU-sized patch CycleGAN as well
pairing:
  model:
    schedule: {n_constant: 1200, n_decay: 400, unit: step}
    log_images_every_n_steps: 100
  trainer: {max_epochs: 1000, max_steps: 1600}
