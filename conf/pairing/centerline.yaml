# Pairing without a CycleGAN (beyond the paper), for styles whose decoration follows the
# stroke (stripes, inline cuts, rails, hatching, dots): each styled exemplar's stroke body
# (decoration gaps closed) is reduced to its centre line and redrawn at the plain width, an
# exactly aligned plain partner; the pairs are mined like a paired style. The CycleGAN keys
# of default.yaml stay (unused) so that experiment overlays compose with either choice.
defaults:
  - default
  - _self_

method: centerline
plain_width: auto        # px | auto (the plain domain's width: Aileron 22.6 px at cap 200)
                         # | median_body (the styled strokes' own body width)
close_radius: font       # px | font (one auto radius for all glyphs) | auto (per glyph)
min_score: 0.8           # glyphs whose decoration does not follow the stroke are dropped
