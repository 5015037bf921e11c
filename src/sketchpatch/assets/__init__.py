"""Files shipped inside the package (installed with it as package data).

``CHECKPOINT_DIR``: pretrained ST checkpoints, one ``<style>.ckpt`` per built-in style (how
each was trained: ``CHECKPOINT_DIR/README.md``), used by ``python -m sketchpatch.stylize
style=<name>`` without ``ckpt=`` and by the demo. ``FONT_DIR``: typefaces we may ship.
"""

from pathlib import Path

ASSETS_DIR = Path(__file__).resolve().parent
CHECKPOINT_DIR = ASSETS_DIR / "checkpoints"


def shipped_styles() -> list[str]:
    """Names of the styles with a shipped checkpoint, sorted."""
    return sorted(p.stem for p in CHECKPOINT_DIR.glob("*.ckpt"))


def shipped_checkpoint(style: str) -> Path | None:
    """The shipped checkpoint of ``style`` (``CHECKPOINT_DIR/<style>.ckpt``), or None."""
    path = CHECKPOINT_DIR / f"{style}.ckpt"
    return path if path.is_file() else None
