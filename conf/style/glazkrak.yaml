# The paper's "Glazkrak" typeface (Fig. 10a), unpaired. The font is not shipped: put
# Glazkrak.ttf in ~/.local/share/sketchpatch/fonts (or a folder named by $SKETCHPATCH_FONTS),
# or pass style.font=PATH.
defaults:
  - typeface
  - _self_
name: glazkrak
font: Glazkrak.ttf
