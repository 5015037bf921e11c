# Your own styled drawing(s) with no plain counterpart: style.styled=FILE_OR_DIR. Black
# strokes on white. Pairs come from the patch CycleGAN against the plain domain (plain=...).
kind: unpaired
name: unpaired
styled: ???
orientation: auto  # auto = relative here (no plain exemplar to measure against) | relative:
                   # ornaments follow the strokes | fixed: fixed angles on the page (hatching)
