"""Where the raw output's stray ink comes from: the shipped models on the validation split
under quilting variants that each switch one possible source off.

    .venv/bin/python -m experiments.quality.fragments.run [--every 4] [--styles ...]

Variants: ``reference`` (the shipped settings), ``strip_1px`` (hybrids keep 1 px of the
finished neighbours instead of the overlap: no feedback of earlier outputs), ``no_margins``
(empty patches that ornaments spilled into are not completed afterwards), and, to split
what the clean-up buys, ``faint_cleared`` / ``detached_cleared`` / ``both_cleared`` (one or
both halves of the shipped clean-up on). Every other output is raw (``clean_paper=0``,
``clean_detached=0``) and scored against the ground truth: fragments
(:func:`sketchpatch.evaluation.defects.fragments`), ink precision and recall at 2 px, the
share of the paper farther than 3 px from the truth's ink that holds faint ink (> 0.1), and
GT SSIM. ``straight``, ``keep_old`` and ``keep_new`` change the seam through each finished
strip (a straight cut half-way, the finished strip kept whole, the new patch's output
written over it); ``context_8`` and ``context_16`` let the network see that many px of the
canvas around each window (``--backend eager``). Writes
``results.json`` and ``results.md`` beside this file.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

import numpy as np
from experiments.common import commit_line, fmt, machine_facts
from scipy import ndimage

from sketchpatch.api import Stylizer
from sketchpatch.data.heldout import load_heldout
from sketchpatch.data.procedural import STYLE_NAMES, apply_style
from sketchpatch.evaluation.defects import fragments, ink_recall
from sketchpatch.evaluation.metrics import ground_truth_similarity
from sketchpatch.evaluation.tables import write_json
from sketchpatch.quilting.cleanup import CLEAN_PAPER

HERE = Path(__file__).resolve().parent
VARIANTS = {
    "reference": {},
    "strip_1px": {"strip": 1},
    "no_margins": {"margins": False},
    "faint_cleared": {"clean_paper": CLEAN_PAPER},
    "detached_cleared": {"clean_detached": "auto"},
    "both_cleared": {"clean_paper": CLEAN_PAPER, "clean_detached": "auto"},
    # the seam through each finished strip: a straight cut half-way (the reference), the
    # finished neighbour's strip kept whole, the new patch's written over it
    "straight": {"seam": "straight"},
    "keep_old": {"seam": "straight", "paste_keep": 1.0},
    "keep_new": {"seam": "straight", "paste_keep": 0.0},
    # the network also sees this many px of the canvas around each window (eager backend)
    "context_8": {"context": 8},
    "context_16": {"context": 16},
}


def validation_subset(every: int) -> dict[str, np.ndarray]:
    """Every ``every``-th validation sketch, by name: ``{name: (1, H, W) ink}``."""
    sketches = load_heldout("validation")
    return {n: sketches[n] for n in sorted(sketches)[::every]}


def faint_on_paper(output: np.ndarray, truth: np.ndarray, reach: float = 3.0) -> float:
    """Share of the pixels farther than ``reach`` px from the truth's ink holding ink > 0.1."""
    far = ndimage.distance_transform_edt(truth[0] <= 0.5) > reach
    return float((output[0][far] > 0.1).mean())


def measure(
    style: str, sketches: dict[str, np.ndarray], variants: list[str], backend: str = "auto"
) -> dict[str, dict[str, float]]:
    """Mean fragments, precision and faint paper ink of each of ``variants`` for one style."""
    model = Stylizer.from_pretrained(style, backend=backend)
    rows = {}
    for variant in variants:
        extra = VARIANTS[variant]
        settings = model.settings(**{"clean_paper": 0, "clean_detached": 0, **extra})
        frag, prec, recall, faint, ssim = [], [], [], [], []
        for ink in sketches.values():
            truth = apply_style(ink, style, 6.0, 0)
            out = model.stylize_ink(ink, settings).styled
            frag.append(fragments(out, truth, 6.0)["count"])
            near = ink_recall(out, truth)
            prec.append(near["precision"])
            recall.append(near["recall"])
            faint.append(faint_on_paper(out, truth))
            ssim.append(ground_truth_similarity(out, truth)["ssim"])
        rows[variant] = {
            "fragments": float(np.mean(frag)),
            "precision_2px": float(np.mean(prec)),
            "recall_2px": float(np.mean(recall)),
            "faint_paper": float(np.mean(faint)),
            "gt_ssim": float(np.mean(ssim)),
        }
        print(style, variant, rows[variant], flush=True)
    return rows


def main(argv: list[str] | None = None) -> None:
    """Measure every style and variant (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--every", type=int, default=4, help="every N-th validation sketch")
    p.add_argument("--styles", nargs="+", default=list(STYLE_NAMES), choices=STYLE_NAMES)
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--name", default="results", help="stem of the record files beside this")
    p.add_argument("--backend", default="auto", help="eager for the context_* variants")
    a = p.parse_args(argv)
    sketches = validation_subset(a.every)
    results = {style: measure(style, sketches, a.variants, a.backend) for style in a.styles}
    command = shlex.join(
        ["python", "-m", "experiments.quality.fragments.run", *(argv or sys.argv[1:])]
    )
    write_json(
        {
            "command": command,
            "git commit": commit_line(),
            "machine": machine_facts(),
            "sketches": list(sketches),
            "results": results,
        },
        HERE / f"{a.name}.json",
    )
    lines = [
        "| style | variant | fragments per sketch | ink precision @ 2 px | ink recall @ 2 px "
        "| faint ink on paper | GT SSIM |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for style, rows in results.items():
        for variant, r in rows.items():
            lines.append(
                f"| {style} | {variant} | {fmt(r['fragments'], 2)} | "
                f"{fmt(r['precision_2px'], 4)} | {fmt(r['recall_2px'], 4)} | "
                f"{fmt(r['faint_paper'], 4)} | {fmt(r['gt_ssim'], 4)} |"
            )
    (HERE / f"{a.name}.md").write_text(
        f"Command: `{command}`; commit `{commit_line()}`; validation sketches: "
        f"{', '.join(sketches)}.\n\n" + "\n".join(lines) + "\n"
    )
    print("\n".join(lines))


if __name__ == "__main__":
    main()
