# Validation-only style 'ticks': never trained into a shipped model (drawn by code, see
# sketchpatch.data.procedural; VALIDATION_STYLE_NAMES).
defaults:
  - base/procedural@_here_
  - _self_

name: ticks
pattern: ticks
