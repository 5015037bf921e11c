"""Inference: patch translators, stylizing one sketch, the method object, and the run's files.

* :mod:`~sketchpatch.inference.translator`: a generator as a batch translator (eager,
  compiled, or an AOT package);
* :mod:`~sketchpatch.inference.sketch`: :class:`QuiltSettings`, :func:`stylize_array` and its
  :class:`StylizeResult` (paper Sec. 3.3);
* :mod:`~sketchpatch.inference.predict`: the one method object of every method (and its
  LightningModule for ``Trainer.predict``; :mod:`sketchpatch.app.methods` builds them);
* :mod:`~sketchpatch.inference.writer` and :mod:`~sketchpatch.inference.run`: sketch files in,
  stylized files and ``manifest.json`` out: ST in a plain loop (no Lightning), the baselines
  through ``Trainer.predict``.
"""
