# Best-first growth from each component's most inked patch: of the patches next to those
# already translated, the most inked goes next (sketchpatch.quilting.orders.ink_first_order).
name: ink_first
seed: 0
