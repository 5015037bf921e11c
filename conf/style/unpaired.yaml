# Your own styled drawing(s) with no plain counterpart: style.styled=FILE_OR_DIR. Black
# strokes on white. Pairs come from the patch CycleGAN against the plain domain (plain=...).
kind: unpaired
name: unpaired
styled: ???
orientation: relative  # relative: ornaments follow the strokes (mining rotates the pairs) |
                       # fixed: fixed angles on the page (hatching): no rotations or flips
