# Built-in paired style 'double' (drawn by code, see sketchpatch.data.procedural).
defaults:
  - base/procedural@_here_
  - _self_

name: double
pattern: double
