# Mined patches are cached here across runs (override with $SKETCHPATCH_CACHE).
cache_dir: ${oc.env:SKETCHPATCH_CACHE,${oc.env:HOME,.}/.cache/sketchpatch}
output_dir: ${hydra:runtime.output_dir}
