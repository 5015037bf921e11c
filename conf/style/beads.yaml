# Built-in paired style 'beads' (drawn by code, see sketchpatch.data.procedural).
defaults:
  - base/procedural@_here_
  - _self_

name: beads
pattern: beads
