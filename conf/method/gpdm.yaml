# @package _global_
# GPDM (Elnekave and Weiss, ECCV 2022): the sketch's pixels optimised coarse to fine so that
# their 7x7 patch distribution matches the styled exemplar's (sliced Wasserstein), starting
# from the sketch; no network, no weights. The exemplar is given as for image_analogies
# (gpdm.exemplar.styled=FILE or builtin=<style>).
method: gpdm
ckpt: null
stylizer:
  _target_: sketchpatch.app.methods.gpdm
  options: ${gpdm}
gpdm:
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
  patch: 7               # patch side in px (paper: 7)
  n_projections: 64      # random directions per step, redrawn every step (paper: 64-256)
  n_patches: 8192        # random patches per image per step (paper: all)
  scale_factor: 0.75     # pyramid factor between levels (paper: 0.75)
  coarsest: 192          # shorter side of the coarsest level (paper: 28-32 px; from the
                         # sketch's layout this coarse, the strokes stay where they are)
  steps: 100             # Adam steps per level (paper: a few hundred)
  lr: 0.03               # Adam learning rate on [0, 1] pixels
  seed: 0
