# @package _global_
# SketchPatch (paper Sec. 3): hybrid quilting with an ST checkpoint (ckpt=PATH); the order,
# grid, paste_keep, margins, stroke, ... settings of stylize.yaml apply.
method: st
