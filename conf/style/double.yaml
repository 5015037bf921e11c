# Built-in paired style 'double' (drawn by code, see sketchpatch.data.procedural).
kind: procedural
name: double
pattern: double
size: 512          # exemplar canvas (px)
stroke_width: 6    # plain stroke width of the exemplar (px)
seed: 0
orientation: relative  # the ornaments follow the strokes: mining rotates the pairs
