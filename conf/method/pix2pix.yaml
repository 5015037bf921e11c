# @package _global_
# Patch pix2pix baseline (paper supplementary): ckpt=PATH of an ST checkpoint, typically
# trained without hybrids (python -m sketchpatch.train data.hybrid.rule=none), applied to
# independent non-overlapping patches (no hybrid stitching).
method: pix2pix
pix2pix:
  pad: ${grid.pad}
  translate_empty: false
stylizer:
  _target_: sketchpatch.app.methods.patchwise
  name: pix2pix
  ckpt: ${oc.select:ckpt,null}
  pad: ${pix2pix.pad}
  max_batch: ${batch}
  translate_empty: ${pix2pix.translate_empty}
  stroke_adjust: ${stroke.adjust}
