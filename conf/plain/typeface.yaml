# Plain domain for unpaired styles: the glyphs of a plain typeface, plain.font=PATH. Default
# (null): Pillow's bundled Aileron Regular, strokes 22.6 px at cap height 200 (0.113 of the
# cap height). Charset, canvas and cap height follow a typeface style when left auto.
kind: typeface
font: null
fonts_dir: null
charset: auto
canvas: auto
cap_height: auto
width_measure: body
close_radius: auto
max_width_ratio: 1.5
