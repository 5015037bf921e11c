"""Data preparation: image and typeface input, patch mining, hybrid training patches."""
