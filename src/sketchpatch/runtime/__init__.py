"""What the code runs on and with: precision and device choice, CPU facts, the ONNX and AOT
translator backends, performance probes, cache folders, atomic file writes, config helpers.

* :mod:`~sketchpatch.runtime.precision`, :mod:`~sketchpatch.runtime.device`,
  :mod:`~sketchpatch.runtime.cpuinfo`: ``precision=auto`` / ``device=auto`` and the CPU facts
  they read (no torch for the CPU facts);
* :mod:`~sketchpatch.runtime.onnx_backend`, :mod:`~sketchpatch.runtime.onnx_int8`,
  :mod:`~sketchpatch.runtime.aot_backend`: a checkpoint's generator as an ONNX file (float32,
  int8) or an AOTInductor package, built once and cached
  (:mod:`~sketchpatch.runtime.cache_dirs`);
* :mod:`~sketchpatch.runtime.perf`: FLOP counts and peak throughput of this machine;
* :mod:`~sketchpatch.runtime.preload`: imports in a background thread;
* :mod:`~sketchpatch.runtime.files`: atomic writes (temp file, fsync, rename);
* :mod:`~sketchpatch.runtime.config_utils`: where the configs live, plain containers of config
  nodes, file-name-safe tags.
"""
