# Any decorative typeface, unpaired: style.font=PATH (.ttf/.otf; .woff/.woff2 with the woff
# extra) or a file name looked up in $SKETCHPATCH_FONTS and ~/.local/share/sketchpatch/fonts.
# Glyphs are scaled so that the mean ink-box height of O, S, G, I equals cap_height.
kind: typeface
name: typeface
font: ???
fonts_dir: null
charset: ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789
canvas: 400        # px, square canvas per glyph
cap_height: 200    # px
orientation: auto  # auto = relative here (no plain exemplar to measure against) | relative:
                   # ornaments follow the strokes | fixed: fixed angles on the page (hatching)
