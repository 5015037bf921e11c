# Your own styled drawing(s) with no plain counterpart: style.styled=FILE_OR_DIR. Black
# strokes on white. Pairs come from the patch CycleGAN against the plain domain (plain=...).
kind: unpaired
name: unpaired
styled: ???
