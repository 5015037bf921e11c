"""Vector output: a stylized sketch traced to SVG, and the SVG rendered back for checking.

Tracing uses ``vtracer`` (a maintained Rust raster-to-vector library, optional extra
``svg-out``) in binary mode on the ink thresholded at 0.5. The ink is first upsampled
``SVG_SUPERSAMPLE`` times with bilinear interpolation, so that the traced outline follows
the anti-aliased edge to a fraction of a pixel and 1 px strokes (hatching) keep their width;
the polygons are drawn in that finer grid and a ``viewBox`` maps them back, so the SVG's
``width`` / ``height`` are the image's size in px. Polygons, not splines: at this sampling
they are as close to the raster and about ten times smaller.

Rendering back (:func:`svg_to_ink`) uses ``resvg-py`` (extra ``svg``), the same renderer that
reads SVG sketches. :func:`svg_agreement` is the round-trip check the tests hold every SVG
to: mean absolute difference at most ``SVG_MAX_MEAN_ABS`` and 1 px tolerant ink IoU at least
``SVG_MIN_IOU_1PX``.
"""

from __future__ import annotations

import io
import re

import numpy as np
from PIL import Image

from sketchpatch.data.io import InputError
from sketchpatch.data.svg_refs import render_svg

# Upsampling before tracing: at 4x the round trip of the built-in styles' ground truths keeps
# a mean abs difference <= 0.015 (2x: 0.026; 1x loses 1 px hatching lines altogether).
SVG_SUPERSAMPLE = 4
SVG_THRESHOLD = 0.5  # ink >= this is traced as ink
# The stated tolerance of SVG -> raster against the PNG (values in [0, 1], ink = 1).
SVG_MAX_MEAN_ABS = 0.02
SVG_MIN_IOU_1PX = 0.99

_SVG_OUT_HINT = "SVG output needs the optional 'svg-out' extra: pip install 'sketchpatch[svg-out]'"
_SVG_IN_HINT = "rendering SVG needs the optional 'svg' extra: pip install 'sketchpatch[svg]'"


class SVGUnavailable(InputError):
    """The optional package for SVG output (or rendering) is not installed; one-line reason."""


def require_vtracer() -> None:
    """Raise :class:`SVGUnavailable` when ``vtracer`` is missing (check before a long run)."""
    try:
        import vtracer  # noqa: F401
    except ImportError as err:
        raise SVGUnavailable(_SVG_OUT_HINT) from err


def ink_to_svg(ink: np.ndarray, supersample: int = SVG_SUPERSAMPLE) -> str:
    """Trace an ink image to an SVG of black filled polygons on a transparent background.

    Args:
        ink: ``(C, H, W)`` or ``(H, W)`` float in [0, 1], ink = 1 (several channels: their
            mean, i.e. the darkness).
        supersample: upsampling factor before tracing (see the module docstring).

    Returns:
        SVG text, ``width="W" height="H"`` in px with a ``viewBox`` of the traced grid.

    Raises:
        SVGUnavailable: ``vtracer`` is not installed.
    """
    try:
        import vtracer
    except ImportError as err:
        raise SVGUnavailable(_SVG_OUT_HINT) from err
    ink = np.asarray(ink, dtype=np.float32)
    dark = ink.mean(axis=0) if ink.ndim == 3 else ink
    h, w = dark.shape
    grey = Image.fromarray(((1 - np.clip(dark, 0, 1)) * 255).round().astype(np.uint8))
    s = max(1, int(supersample))
    if s > 1:
        grey = grey.resize((w * s, h * s), Image.BILINEAR)
    # black (0) where the interpolated ink reaches the threshold, white elsewhere
    paper = np.where(np.asarray(grey) <= (1 - SVG_THRESHOLD) * 255, 0, 255).astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(paper).save(buf, format="PNG")
    svg = vtracer.convert_raw_image_to_svg(
        buf.getvalue(), img_format="png", colormode="binary", mode="polygon", filter_speckle=0
    )
    size = f'width="{w}" height="{h}" viewBox="0 0 {w * s} {h * s}"'
    svg, n = re.subn(r'width="\d+" height="\d+"', size, svg, count=1)
    if n != 1:  # vtracer changed its header: fail loudly rather than write a wrong size
        raise RuntimeError("unexpected SVG header from vtracer")
    return svg


def svg_to_ink(svg: str) -> np.ndarray:
    """Render SVG text on white at its own size: ``(1, H, W)`` float32 in [0, 1], ink = 1.

    The SVG may reference no files or URLs (:func:`sketchpatch.data.svg_refs.confine_svg`).

    Raises:
        SVGUnavailable: ``resvg-py`` is not installed.
        SVGReferenceError: the SVG references a file or URL.
    """
    try:
        png = render_svg(svg, None)
    except ImportError as err:
        raise SVGUnavailable(_SVG_IN_HINT) from err
    with Image.open(io.BytesIO(png)) as im:
        grey = np.asarray(im.convert("L"), dtype=np.float32)
    return (1 - grey / 255)[None]


def svg_agreement(ink: np.ndarray, rendered: np.ndarray) -> dict[str, float]:
    """How well a rendered SVG matches the raster it was traced from.

    Args:
        ink: ``(C, H, W)`` raster, ink = 1 (several channels: their mean).
        rendered: ``(1, H, W)`` the SVG rendered back (:func:`svg_to_ink`).

    Returns:
        ``mean_abs``: mean absolute difference; ``iou``: IoU of the ink masks (>= 0.5);
        ``iou_1px``: the share of both masks' ink lying within 1 px (8-neighbourhood) of
        the other's ink, 1 when neither has ink.
    """
    from scipy import ndimage  # imported on use: off the start-up of a call without SVG

    a = np.asarray(ink, dtype=np.float32)
    a = a.mean(axis=0) if a.ndim == 3 else a
    b = np.asarray(rendered, dtype=np.float32).reshape(a.shape)
    ma, mb = a >= SVG_THRESHOLD, b >= SVG_THRESHOLD
    union = (ma | mb).sum()
    ring = np.ones((3, 3), bool)
    near_b, near_a = ndimage.binary_dilation(mb, ring), ndimage.binary_dilation(ma, ring)
    total = ma.sum() + mb.sum()
    return {
        "mean_abs": float(np.abs(a - b).mean()),
        "iou": float((ma & mb).sum() / union) if union else 1.0,
        "iou_1px": float(((ma & near_b).sum() + (mb & near_a).sum()) / total) if total else 1.0,
    }
