"""sketchpatch: exemplar-based sketch stylization by seamless patch-level synthesis.

Internal image convention used everywhere inside the package (converted only at file I/O):
``float32`` arrays of shape ``(C, H, W)`` with values in ``[0, 1]`` where **ink = 1** and
white paper = 0. For RGB natural-media styles each channel is ``1 - rgb``. Networks see
``2 * ink - 1`` (ink = +1, paper = -1). Mined patches are stored as ``uint8`` with ink = 255.
"""

__version__ = "0.1.0"

# The Python API, imported on first use so that ``import sketchpatch`` stays light (no torch).
_LAZY = {"Stylizer": "sketchpatch.api", "StylizedImage": "sketchpatch.api"}
__all__ = ["Stylizer", "StylizedImage", "__version__"]


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'sketchpatch' has no attribute {name!r}")
