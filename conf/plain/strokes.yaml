# Plain domain for unpaired styles: the procedural stroke library (lines, arcs, circles,
# spirals, crossings, corners). stroke_width: auto = the styled exemplar's estimated width.
kind: strokes
stroke_width: auto
size: 512
n_images: 4
seed: 0
