"""Inference-time quilting: cut a sketch into overlapping patches and stitch styled hybrids.

Pure numpy / scipy (paper, Sec. 3.3 "Inference time"). Images are ``float32`` ``(C, H, W)`` in
``[0, 1]`` with ink = 1.

Typical use::

    canvas, grid = build_canvas(sketch)
    traversal = make_traversal("bfs_mst", canvas, grid, seed=0)
    styled, info = quilt(canvas, grid, traversal, translate)
    out = place_back(styled, grid, crop=True)
"""

from sketchpatch.quilting.cleanup import CLEAN_PAPER, clean_paper, drop_detached
from sketchpatch.quilting.graph import components, overlap_graph, patch_ink, strip_area
from sketchpatch.quilting.grid import (
    CANVAS_PAD,
    OUTPUT_MARGIN,
    OVERLAP,
    PATCH_SIZE,
    PatchGrid,
    build_canvas,
    place_back,
)
from sketchpatch.quilting.orders import (
    ORDERS,
    ROOT_INK,
    Traversal,
    bfs_mst_order,
    bfs_order,
    ink_first_order,
    make_traversal,
    max_overlap_forest,
    raster_order,
    stroke_first_order,
)
from sketchpatch.quilting.quilt import (
    MARGINS,
    MAX_BATCH,
    PASTE_KEEP,
    SEED_CLEARANCE,
    QuiltInfo,
    Translator,
    margin_candidates,
    quilt,
    seed_area,
    wavefront_levels,
)
from sketchpatch.quilting.render import order_image, save_gif

__all__ = [
    "CANVAS_PAD",
    "CLEAN_PAPER",
    "MARGINS",
    "MAX_BATCH",
    "ORDERS",
    "OUTPUT_MARGIN",
    "OVERLAP",
    "PASTE_KEEP",
    "PATCH_SIZE",
    "ROOT_INK",
    "SEED_CLEARANCE",
    "PatchGrid",
    "QuiltInfo",
    "Translator",
    "Traversal",
    "bfs_mst_order",
    "bfs_order",
    "ink_first_order",
    "stroke_first_order",
    "build_canvas",
    "clean_paper",
    "components",
    "drop_detached",
    "make_traversal",
    "margin_candidates",
    "max_overlap_forest",
    "order_image",
    "overlap_graph",
    "patch_ink",
    "place_back",
    "quilt",
    "raster_order",
    "save_gif",
    "seed_area",
    "strip_area",
    "wavefront_levels",
]
