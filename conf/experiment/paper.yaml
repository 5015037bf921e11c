# @package _global_
# The paper's recipe (Sec. 4 and the reference implementation): ResNet-9 ngf 64, PatchGAN
# ndf 64, batch 64, d = 8 degrees, p = 8 px, 100 epochs constant + 100 epochs linear decay.
# GPU-sized.
defaults:
  - override /net: paper
model:
  schedule: {n_constant: 100, n_decay: 100, unit: epoch}
data:
  batch_size: 64
  mining: {rotation_step: 8.0, stride: 8}
trainer:
  max_epochs: 200
