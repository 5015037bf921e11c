"""``python -m sketchpatch.train_baseline baseline=fscg|pbcg style=<name>``: train a baseline.

* ``fscg``: the full-sketch CycleGAN (paper Sec. 4.2) on whole styled and plain glyphs
  (:mod:`sketchpatch.data.style_source`), each rotated in ``fscg.rotation_step`` degree steps
  and normalised to ``fscg.resolution`` px (:mod:`sketchpatch.baselines.fscg`); checkpoint in
  ``<output_dir>/checkpoints/last.ckpt`` (kind ``fscg``).
* ``pbcg``: the patch CycleGAN whose plain-to-styled generator is the PBCG baseline. For an
  unpaired style it is the pairing stage's CycleGAN (:mod:`sketchpatch.stages.pairing`); for a
  paired style the styled and plain exemplars are mined as two unaligned domains and the same stage
  trains it. Settings: ``pairing.*`` and ``data.mining.*``; checkpoint cached under
  ``paths.cache_dir`` (kind ``cyclegan``).

The config is ``train.yaml`` plus ``baseline`` and ``fscg`` (``conf/train_baseline.yaml``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import hydra
import lightning as L
from omegaconf import DictConfig

from sketchpatch.app.cli import command, exit_on_user_error
from sketchpatch.baselines.fit import train_fscg, train_pbcg
from sketchpatch.runtime.config_utils import CONFIG_DIR

BASELINES = ("fscg", "pbcg")


def train_baseline(cfg: DictConfig) -> dict[str, Any]:
    """Train the baseline ``cfg.baseline`` (``fscg`` or ``pbcg``).

    Returns:
        ``{"checkpoint", "output_dir", ...}``; the checkpoint path is also written to
        ``<output_dir>/checkpoint.txt``.
    """
    L.seed_everything(int(cfg.seed), workers=True)
    name = str(cfg.baseline)
    if name not in BASELINES:
        raise ValueError(f"unknown baseline {name!r}: choose one of {', '.join(BASELINES)}")
    result = train_fscg(cfg) if name == "fscg" else train_pbcg(cfg)
    # the PBCG checkpoint lives in the stage cache: name it next to the run's other outputs
    (Path(result["output_dir"]) / "checkpoint.txt").write_text(result["checkpoint"] + "\n")
    return result


@command("train_baseline")
@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="train_baseline")
@exit_on_user_error
def main(cfg: DictConfig) -> None:
    """Hydra entry point; see :func:`train_baseline`."""
    print(train_baseline(cfg)["checkpoint"])


if __name__ == "__main__":
    main()
