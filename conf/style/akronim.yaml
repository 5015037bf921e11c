# The paper's "Akronim" typeface (Fig. 10b), unpaired. The font is not shipped: put
# Akronim-Regular.ttf in ~/.local/share/sketchpatch/fonts (or a folder named by
# $SKETCHPATCH_FONTS), or pass style.font=PATH.
defaults:
  - typeface
  - _self_
name: akronim
font: Akronim-Regular.ttf
