"""Files shipped inside the package (installed with it as package data).

``CHECKPOINT_DIR``: pretrained ST checkpoints, one ``<style>.ckpt`` per built-in style, looked
up by the demo (none are shipped yet; the demo then uses only the model it trains).
"""

from pathlib import Path

ASSETS_DIR = Path(__file__).resolve().parent
CHECKPOINT_DIR = ASSETS_DIR / "checkpoints"


def shipped_checkpoint(style: str) -> Path | None:
    """The shipped checkpoint of ``style`` (``CHECKPOINT_DIR/<style>.ckpt``), or None."""
    path = CHECKPOINT_DIR / f"{style}.ckpt"
    return path if path.is_file() else None
