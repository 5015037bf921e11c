"""Pipeline stages a style needs before the ST network trains, each cached on disk.

* :mod:`~sketchpatch.stages.mining`: patch stacks from exemplars (paired or one domain);
* :mod:`~sketchpatch.stages.width`: stroke width of the styled exemplars;
* :mod:`~sketchpatch.stages.pairing`: patch CycleGAN and generated plain partners for an
  unpaired style (paper Sec. 3.6);
* :mod:`~sketchpatch.stages.cache`: the one cache helper (stage key, done marker; the atomic
  writes are :mod:`sketchpatch.runtime.files`).
"""
