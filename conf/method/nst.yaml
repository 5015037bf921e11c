# @package _global_
# Gatys et al. 2016 neural style transfer (paper Sec. 4.2), style image from nst.exemplar
# (keys as image_analogies.exemplar; the paper: a 6x6 glyph grid). Needs pretrained VGG-19
# weights as a local file, nst.weights=PATH (a torchvision-layout vgg19 state_dict); without
# it the method stops with a one-line error. No checkpoint.
method: nst
ckpt: null
stylizer:
  _target_: sketchpatch.app.methods.nst
  options: ${nst}
nst:
  weights: null
  exemplar:
    styled: null
    plain: null
    builtin: null
    glyphs: true
    size: 512
    stroke_width: 6
    seed: 0
    font: null
    plain_font: null
    fscg: null
    canvas: 400
    cap_height: 200
  steps: 300
  optimizer: lbfgs       # lbfgs | adam
  lr: 1.0
  content_weight: 1.0
  style_weight: 1.0e6
  content_layers: [relu4_2]
  style_layers: [relu1_1, relu2_1, relu3_1, relu4_1, relu5_1]
  init: content          # content | noise
  max_side: 512          # optimise at most this large (px), then resize back
  seed: 0
