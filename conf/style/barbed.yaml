# Built-in paired style 'barbed' (drawn by code, see sketchpatch.data.procedural).
defaults:
  - base/procedural@_here_
  - _self_

name: barbed
pattern: barbed
