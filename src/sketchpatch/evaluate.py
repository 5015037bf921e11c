"""Score a stylization run folder.

``python -m sketchpatch.evaluate run=RUN_DIR [exemplar=IMAGE] [inputs=DIR] [truth=DIR]``
writes ``metrics.json``, ``metrics.md`` and ``contact_sheet.png`` into ``RUN_DIR`` and prints
the table. Bad input prints one ``error: ...`` line and exits with code 2.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import hydra
from omegaconf import DictConfig, OmegaConf

from sketchpatch.app.cli import command, exit_on_user_error
from sketchpatch.data.io import InputError
from sketchpatch.evaluation.report import load_run, run_contact_sheet, score_run
from sketchpatch.evaluation.tables import write_json, write_markdown_table
from sketchpatch.runtime.config_utils import CONFIG_DIR


def _optional(cfg: DictConfig, key: str) -> str | None:
    value = cfg.get(key)
    return None if value in (None, "") else str(value)


def evaluate(cfg: DictConfig) -> dict[str, Any]:
    """Score the run folder ``cfg.run`` and write the reports into it.

    Args:
        cfg: the composed ``evaluate`` config (``run``, ``exemplar``, ``inputs``, ``truth``,
            ``metrics``, ``outputs``).

    Returns:
        The results of :func:`sketchpatch.evaluation.report.score_run`.

    Raises:
        InputError: ``run`` not given, or a missing / malformed run folder, manifest or image.
    """
    if OmegaConf.is_missing(cfg, "run") or _optional(cfg, "run") is None:
        raise InputError("run=RUN_DIR is required (a folder written by sketchpatch.stylize)")
    run_dir = Path(str(cfg.run))
    run = load_run(
        run_dir,
        exemplar=_optional(cfg, "exemplar"),
        inputs=_optional(cfg, "inputs"),
        truth=_optional(cfg, "truth"),
    )
    style_kwargs = OmegaConf.to_container(cfg.metrics.style, resolve=True)
    style_kwargs["scales"] = tuple(style_kwargs["scales"])
    results = score_run(
        run,
        style_kwargs=style_kwargs,
        sigma=float(cfg.metrics.blur_sigma),
        seam_cut=cfg.metrics.seam_cut,
    )
    out = cfg.outputs
    write_json(results, run_dir / out.json)
    table = write_markdown_table(results, run_dir / out.markdown)
    run_contact_sheet(run, run_dir / out.contact_sheet, cell=out.cell, font_size=out.font_size)
    print(table, end="")
    print(f"wrote {out.json}, {out.markdown} and {out.contact_sheet} in {run_dir}")
    return results


# An absolute path: Hydra then reads the folder as files, whichever way the module was started
# (``python -m``, a console script, an import); a module-relative "conf" would be looked up as
# the package ``sketchpatch.conf``, which needs an ``__init__.py`` there.


@command("evaluate")
@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="evaluate")
@exit_on_user_error
def main(cfg: DictConfig) -> None:
    """Hydra entry point; see :func:`evaluate`."""
    evaluate(cfg)


if __name__ == "__main__":
    main()
