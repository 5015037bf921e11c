# Your own paired exemplar: style.styled=PATH style.plain=PATH (two files, or two folders
# whose images are matched by name). Black strokes on white; aligned pixel for pixel.
kind: paired
name: paired
styled: ???
plain: ???
orientation: auto  # auto (measured on the exemplar pair) | relative: ornaments follow the
                   # strokes (mining rotates the pairs) | fixed: fixed angles on the page
                   # (e.g. hatching): no rotations but the half turn, no flips
