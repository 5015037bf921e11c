# Network sizes of the paper (Sec. 3.2-3.4; the reference implementation's networks): a
# ResNet generator with 9 blocks and 64 filters, a 3-layer PatchGAN with 64. Used by the ST
# network and by the CycleGANs (pairing stage, PBCG, FSCG).
generator:
  ngf: 64
  n_blocks: 9
  norm: instance
  dropout: 0.0
discriminator:
  ndf: 64
  n_layers: 3
  norm: instance
