# @package _global_
# A small ST network that learns a built-in style on a 2-core CPU in a few minutes (make demo).
defaults:
  - override /net: demo
style:
  size: 384
model:
  # unit step = one batch (max_steps counts G and D): constant 1500 batches, decay over 500
  schedule: {n_constant: 1500, n_decay: 500, unit: step}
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
  # make demo caps training at 5 minutes (trainer.max_time): on a CPU too slow for the 2000
  # batches the schedule shrinks to what fits, so its decay still runs
  schedule_to_time_budget:
    _target_: sketchpatch.training.callbacks.ScheduleToTimeBudget
preview:
  enabled: false
# unpaired styles (style=unpaired / typeface): a CPU-sized patch CycleGAN as well
pairing:
  model:
    schedule: {n_constant: 600, n_decay: 200, unit: step}   # of its 800 batches
    log_images_every_n_steps: 100
  trainer: {max_epochs: 1000, max_steps: 1600}
