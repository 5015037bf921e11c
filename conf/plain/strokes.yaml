# Plain domain for unpaired styles: the procedural stroke library (lines, arcs, circles,
# spirals, crossings, corners, waves, polygons) drawn at one stroke width.
kind: strokes
stroke_width: auto     # auto = width_ratio x the styled exemplar's estimated stroke width
width_ratio: 1.0
width_measure: body    # body: width of the closed stroke body; lines: of the drawn lines
close_radius: auto     # closing radius of "body" (auto = 3/16 of the patch size)
max_width_ratio: 1.5   # warn when styled and plain widths differ by more than this
size: 512
n_images: 4
seed: 0
