"""Test helpers: compose the package's Hydra configs in-process, write synthetic exemplars."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig
from PIL import Image

from sketchpatch.app.configs import register_configs

CONF = Path(__file__).resolve().parents[1] / "conf"
# the nodes conf/stylize.yaml's defaults name (stylize_defaults, ...) live in Hydra's
# ConfigStore: stored on import, so a test that composes with CONF directly finds them
# whichever test ran before it (idempotent)
register_configs()
# the smallest networks the training modules build: untrained checkpoints for plumbing tests
TINY = {
    "generator": {"ngf": 4, "n_blocks": 1},
    "discriminator": {"ndf": 4, "n_layers": 2},
    "loss": {"w_disc": 0.0},
    "optim": {},
    "schedule": {"n_constant": 1, "n_decay": 1},
    "channels_last": False,
}


def compose_cfg(name: str, overrides: list[str], output_dir: Path, cache_dir: Path) -> DictConfig:
    """Compose ``conf/<name>.yaml`` with overrides, outputs and cache under tmp folders."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            name,
            overrides=[
                *overrides,
                f"paths.output_dir={output_dir}",
                f"paths.cache_dir={cache_dir}",
            ],
        )


def write_paper_png(path: Path, ink: np.ndarray) -> Path:
    """Write a ``(1, H, W)`` ink array (ink = 1) as a black-on-white PNG."""
    Image.fromarray((255 - np.rint(ink[0] * 255)).astype(np.uint8)).save(path)
    return path


def run_main(command: str, args: list[str], monkeypatch, capsys) -> tuple[int, list[str], str]:
    """``python -m sketchpatch.<command> *args`` in-process (``command``: ``stylize``,
    ``train``, ``train_baseline`` or ``evaluate``, imported on first use): (exit code, error
    lines, stderr)."""
    monkeypatch.setattr(sys, "argv", [f"sketchpatch.{command}", *args])
    try:
        importlib.import_module(f"sketchpatch.{command}").main()
        code = 0
    except SystemExit as exit_:
        code = exit_.code if isinstance(exit_.code, int) else 1
    err = capsys.readouterr().err
    return code, [ln for ln in err.splitlines() if ln.startswith("error: ")], err
