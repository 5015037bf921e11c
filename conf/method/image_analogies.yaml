# @package _global_
# Image Analogies (Hertzmann et al. 2001; paper Sec. 4.2): A : A' :: sketch : output. No
# checkpoint. A' / A come from image_analogies.exemplar (first source given wins):
#   styled=FILE plain=FILE   a paired exemplar (A' and its aligned plain version A)
#   builtin=<hatched|beads|double|barbed>   a built-in style's training exemplar, or with
#                            glyphs=true the 6x6 grids of its 36 glyphs
#   font=FONT                a typeface's 6x6 glyph grid; A from fscg=CKPT (the paper's way,
#                            aligned) or plain_font (null: Pillow's bundled font; not aligned)
method: image_analogies
ckpt: null
stylizer:
  _target_: sketchpatch.app.methods.image_analogies
  options: ${image_analogies}
image_analogies:
  exemplar:
    styled: null
    plain: null
    builtin: null
    glyphs: false
    size: 512            # built-in training exemplar side (conf/style/<name>.yaml: 512)
    stroke_width: 6
    seed: 0
    font: null
    plain_font: null
    fscg: null
    canvas: 400
    cap_height: 200
  channels: 1
  levels: 3              # Gaussian pyramid levels
  patch: 5               # fine neighbourhood (px, odd)
  coarse_patch: 3
  kappa: 2.0             # coherence: larger favours coherent copies of A'
  search: kdtree         # kdtree | static | brute
  pca_dims: 25
  seed: 0
