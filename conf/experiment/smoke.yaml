# @package _global_
# Tiny networks, few patches, a few steps: a CPU check of the whole path in seconds.
defaults:
  - override /net: tiny
model:
  schedule: {n_constant: 1, n_decay: 1, unit: epoch}
  log_images_every_n_steps: 2
  channels_last: false
data:
  batch_size: 8
  mining: {rotation_step: 90.0, stride: 24, max_patches: 512}
trainer:
  max_epochs: 2
  limit_train_batches: 3
  log_every_n_steps: 1
  enable_model_summary: false
callbacks:
  periodic_checkpoint: {every_n_epochs: 1}
pairing:
  batch_size: 8
  model:
    schedule: {n_constant: 1, n_decay: 1, unit: epoch}
    log_images_every_n_steps: 2
    channels_last: false
  trainer: {max_epochs: 2}
  infer: {batch_size: 64}
plain:
  size: 256
  n_images: 2
