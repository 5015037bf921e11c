# Seamless-translation GAN at the paper's sizes (Sec. 3.2-3.4; REFERENCE.md "Networks").
_target_: sketchpatch.models.st_gan.SeamlessTranslationGAN
_convert_: all
generator:
  ngf: 64
  n_blocks: 9
  norm: instance
  dropout: 0.0
discriminator:
  ndf: 64
  n_layers: 3
  norm: instance
loss: ${loss}
optim:
  lr: 2.0e-4
  beta1: 0.5
  beta2: 0.999
schedule:        # 100 epochs constant + 100 epochs linear decay to 0
  n_constant: 100
  n_decay: 100
  unit: epoch    # or: step
patch_size: ${data.mining.patch_size}
channels: ${data.channels}
log_images_every_n_steps: 200
channels_last: true
compile: false   # true: torch.compile the networks (about 1.5x faster bf16 steps after 1-2 min)
