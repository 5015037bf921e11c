"""Small pure helpers on ink images that every layer shares.

* :mod:`~sketchpatch.imaging.ink`: the one internal polarity (ink = 1) and its conversions;
* :mod:`~sketchpatch.imaging.strokes`: stroke width, measured and changed;
* :mod:`~sketchpatch.imaging.viz`: image grids for TensorBoard and contact sheets.
"""
