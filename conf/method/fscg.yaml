# @package _global_
# Full-sketch CycleGAN baseline (paper Sec. 4.2): ckpt=PATH of an fscg checkpoint
# (python -m sketchpatch.train_baseline baseline=fscg); the whole sketch is resized to the
# training resolution, translated by g_ba and resized back.
method: fscg
stylizer:
  _target_: sketchpatch.app.methods.fscg
  ckpt: ${oc.select:ckpt,null}
