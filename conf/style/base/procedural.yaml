# What every built-in procedural style shares (each conf/style/<name>.yaml adds its name).
kind: procedural
size: 512          # exemplar canvas (px)
stroke_width: 6    # plain stroke width of the exemplar (px)
seed: 0
orientation: auto  # auto (measured on the exemplar pair) | relative: ornaments follow the
                   # strokes (mining rotates the pairs) | fixed: fixed angles on the page
                   # (e.g. hatching): no rotations but the half turn, no flips
