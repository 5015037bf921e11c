# @package _global_
# SketchPatch (paper Sec. 3): hybrid quilting with an ST checkpoint (ckpt=PATH); the order,
# grid, paste_keep, margins, stroke, ... settings of stylize.yaml apply.
method: st
stylizer:
  _target_: sketchpatch.app.methods.st
  ckpt: ${oc.select:ckpt,null}
  style: ${oc.select:style.name,null}
  compile: ${compile}
  backend: ${backend}
  device: ${device}          # the run's device and precision: backend=auto chooses by them
  precision: ${precision}
  settings:
    order: ${order.name}
    seed: ${oc.select:order.seed,0}
    overlap: ${grid.overlap}
    pad: ${grid.pad}
    paste_keep: ${paste_keep}
    seam: ${seam}
    strip: ${grid.strip}
    strip_notch: ${grid.strip_notch}
    defer: ${grid.defer}
    wavefront: ${wavefront}
    max_batch: ${batch}
    margins: ${margins}
    clean_paper: ${clean_paper}
    clean_detached: ${clean_detached}
    stroke_adjust: ${stroke.adjust}
    seed_orientation: ${seed_orientation}
    crop: ${crop.enabled}
    crop_margin: ${crop.margin}
    record_frames: ${gif}
