# Built-in paired style: outlined strokes filled with diagonal hatching (drawn by code).
defaults:
  - base/procedural@_here_
  - _self_

name: hatched
pattern: hatched
