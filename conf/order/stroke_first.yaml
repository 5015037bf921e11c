# Best-first growth in which a patch waits for the neighbours holding the strokes just outside
# its window (sketchpatch.quilting.orders.stroke_first_order).
name: stroke_first
seed: 0
