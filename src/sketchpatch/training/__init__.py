"""Lightning wiring of the training runs (the ST run, the CycleGAN stage, the baselines).

* :mod:`~sketchpatch.training.trainer`: a Trainer from its config node, resume checks, the
  rotation augmentation fitted to a style;
* :mod:`~sketchpatch.training.callbacks`: checkpoints and the time-budget schedule;
* :mod:`~sketchpatch.training.orientation`: whether a style's ornaments turn with its
  strokes (the augmentation it is mined with).
"""
