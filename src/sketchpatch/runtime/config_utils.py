"""Small helpers shared by the Hydra entry points and stages: where the configs live, plain
containers from config nodes, file-name-safe tags, the error of a bad config value."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

# absolute, so console scripts and in-process calls find it too (conf/ is no module)
CONFIG_DIR = str(Path(__file__).resolve().parents[1] / "conf")


class ConfigError(ValueError):
    """A config value of the wrong type or out of range (one-line message)."""


def to_container(node: Any) -> Any:
    """A resolved plain ``dict`` of a ``DictConfig``; anything else is returned as is."""
    return OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node


def file_tag(text: str) -> str:
    """``text`` with every character but letters, digits, ``-`` and ``_`` replaced by ``_``
    (``"style"`` when empty): safe in cache file names."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text) or "style"
