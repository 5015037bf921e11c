# Network sizes of the paper (Sec. 3.2-3.4; the reference implementation's networks): a
# ResNet generator with 9 blocks and 64 filters, a 3-layer PatchGAN with 64. Used by the ST
# network and by the CycleGANs (pairing stage, PBCG, FSCG).
generator:
  ngf: 64
  n_blocks: 9
  norm: instance
  dropout: 0.0
  # > 0: ink fainter than this is output as exact paper (nn.generators.PaperSnap; measured
  # worse on the validation split, experiments/quality/clean_raw)
  paper_snap: 0.0
  # paper wherever the input has no ink within this many px (nn.generators.reach_gate): auto
  # measures it on the training pairs (stages.reach.style_reach), a number gives it, 0: off.
  # The CycleGANs of the pairing stage and PBCG do not use it.
  reach: auto
discriminator:
  ndf: 64
  n_layers: 3
  norm: instance
