"""Inference: patch translators, stylizing one sketch, the methods, and the run's files.

* :mod:`~sketchpatch.inference.translator`: a generator as a batch translator (eager or
  compiled);
* :mod:`~sketchpatch.inference.sketch`: :class:`QuiltSettings`, :func:`stylize_array` and its
  :class:`StylizeResult` (paper Sec. 3.3);
* :mod:`~sketchpatch.inference.predict`: the one predict LightningModule of every method;
* :mod:`~sketchpatch.inference.methods`: ST and the baselines, the ``_target_`` of each
  ``conf/method/<name>.yaml``;
* :mod:`~sketchpatch.inference.writer` and :mod:`~sketchpatch.inference.run`: sketch files in,
  stylized files and ``manifest.json`` out, through ``Trainer.predict``.
"""
