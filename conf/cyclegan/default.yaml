# The CycleGAN block shared by the patch CycleGAN (pairing stage, PBCG: pairing.model) and the
# full-sketch CycleGAN (FSCG: fscg.model): CycleGAN's networks (sizes from net=...), losses,
# optimiser and image pool. Each user adds its _target_, schedule and geometry.
_convert_: all
generator:
  ngf: ${net.generator.ngf}
  n_blocks: ${net.generator.n_blocks}
  norm: ${net.generator.norm}
  dropout: ${net.generator.dropout}
discriminator:
  ndf: ${net.discriminator.ndf}
  n_layers: ${net.discriminator.n_layers}
  norm: ${net.discriminator.norm}
loss: {lambda_a: 10.0, lambda_b: 10.0, lambda_identity: 0.5, gan_mode: lsgan}
optim: {lr: 2.0e-4, beta1: 0.5, beta2: 0.999}
pool_size: 50
channels: ${data.channels}
channels_last: false  # NCHW trains 5-11% faster than channels-last on CPU (speed/bench_train)
