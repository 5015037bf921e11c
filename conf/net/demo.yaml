# Small networks that learn a built-in style on a 2-core CPU in minutes (experiment=demo).
defaults:
  - paper
  - _self_
generator: {ngf: 16, n_blocks: 3}
discriminator: {ndf: 16, n_layers: 3}
