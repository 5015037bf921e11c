# Network sizes of the paper (Sec. 3.2-3.4; the reference implementation's networks): a
# ResNet generator with 9 blocks and 64 filters, a 3-layer PatchGAN with 64. Used by the ST
# network and by the CycleGANs (pairing stage, PBCG, FSCG).
generator:
  ngf: 64
  n_blocks: 9
  norm: instance
  dropout: 0.0
  # > 0: ink fainter than this is output as exact paper (nn.generators.PaperSnap)
  paper_snap: 0.0
  # > 0: paper wherever the input has no ink within this many px (nn.generators.reach_gate);
  # auto: measured on the training pairs (stages.reach.style_reach); 0: off
  reach: 0
discriminator:
  ndf: 64
  n_layers: 3
  norm: instance
