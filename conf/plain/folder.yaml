# Plain domain for unpaired styles: your own plain sketches, plain.images=FILE_OR_DIR
# (black strokes on white, of about the styled exemplar's stroke weight).
kind: folder
images: ???
width_measure: body
close_radius: auto
max_width_ratio: 1.5
