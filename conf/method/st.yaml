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
  # settings: the QuiltSettings of stylize.yaml's keys (grid.overlap, paste_keep, order,
  # ...), read by sketchpatch.app.methods.quilt_settings through inference/limits.py
