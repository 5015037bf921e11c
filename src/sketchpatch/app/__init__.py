"""The command line's side of the package: one exit-code contract, the config checks, the
methods of ``conf/method/<name>.yaml``.

* :mod:`~sketchpatch.app.cli`: exit codes and the one error line, Hydra composition, the
  preflight callback;
* :mod:`~sketchpatch.app.config_check`: types and ranges of a composed config;
* :mod:`~sketchpatch.app.methods`: the ``_target_`` builders of ST (through
  :class:`sketchpatch.api.Stylizer`) and of the baselines.
"""
