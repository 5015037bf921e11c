# Tiny networks: a CPU check of the whole path in seconds (experiment=smoke, tests).
defaults:
  - paper
  - _self_
generator: {ngf: 8, n_blocks: 1}
discriminator: {ndf: 8, n_layers: 2}
