# Built-in paired style: outlined strokes filled with diagonal hatching (drawn by code).
kind: procedural
name: hatched
pattern: hatched
size: 512          # exemplar canvas (px)
stroke_width: 6    # plain stroke width of the exemplar (px)
seed: 0
orientation: fixed     # 45-degree hatching on the page: no rotations (but the half turn) or flips
