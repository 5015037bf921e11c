# The paper's "Akronim" typeface (Fig. 10b), unpaired. Shipped with the package
# (sketchpatch/assets/fonts, SIL Open Font License 1.1), so this works out of the box; an
# Akronim-Regular.ttf in $SKETCHPATCH_FONTS or ~/.local/share/sketchpatch/fonts is used
# instead when present, and style.font=PATH picks any other file.
defaults:
  - typeface
  - _self_
name: akronim
font: Akronim-Regular.ttf
