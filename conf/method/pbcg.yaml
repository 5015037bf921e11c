# @package _global_
# Patch-based CycleGAN baseline (paper Sec. 4.2): ckpt=PATH of a patch CycleGAN (the pairing
# stage's, or python -m sketchpatch.train_baseline baseline=pbcg); its plain-to-styled g_ba
# translates each non-overlapping 64 px patch on its own. stroke.adjust and batch apply.
method: pbcg
pbcg:
  pad: ${grid.pad}          # paper px around the ink box before tiling (as the ST canvas)
  translate_empty: false    # patches without ink stay paper
stylizer:
  _target_: sketchpatch.app.methods.patchwise
  name: pbcg
  ckpt: ${oc.select:ckpt,null}
  pad: ${pbcg.pad}
  max_batch: ${batch}
  translate_empty: ${pbcg.translate_empty}
  stroke_adjust: ${stroke.adjust}
