# Seamless-translation GAN (Sec. 3.2-3.4), networks of the sizes of net=paper|demo|tiny.
_target_: sketchpatch.models.st_gan.SeamlessTranslationGAN
_convert_: all
generator:
  ngf: ${net.generator.ngf}
  n_blocks: ${net.generator.n_blocks}
  norm: ${net.generator.norm}
  dropout: ${net.generator.dropout}
  paper_snap: ${net.generator.paper_snap}
  reach: ${net.generator.reach}
discriminator:
  ndf: ${net.discriminator.ndf}
  n_layers: ${net.discriminator.n_layers}
  norm: ${net.discriminator.norm}
loss: ${loss}
optim:
  lr: 2.0e-4
  beta1: 0.5
  beta2: 0.999
schedule:        # 100 epochs constant + 100 epochs linear decay to 0
  n_constant: 100
  n_decay: 100
  unit: epoch    # or: step (one batch: a G and a D update, i.e. 2 of trainer.max_steps)
patch_size: ${data.mining.patch_size}
channels: ${data.channels}
log_images_every_n_steps: 200
channels_last: false  # NCHW trains 5-11% faster than channels-last on CPU (speed/bench_train)
compile: false   # true: torch.compile the networks (about 1.5x faster bf16 steps after 1-2 min)
self_strips: 0.0  # share of hybrids whose styled border is G's own (detached) output
ema: 0.0        # decay of an EMA of G's weights (e.g. 0.999), saved as the generator; 0: none
context: ${data.hybrid.context}  # losses on the centre window of ringed training crops
