"""Where in the patch grid and how far from the stroke the raw output's fragments lie.

    .venv/bin/python -m experiments.quality.fragments.where [--every 4] [--styles ...]

The shipped models (eager torch, float32) stylize every ``--every``-th **validation**
sketch with the shipped settings, raw (no clean-up; ``--context``: the network also sees
that many px around each window). For every ink pixel of the output, and for the pixels of its
fragments (:func:`sketchpatch.evaluation.defects.fragment_mask`: pieces touching none of
the truth's ink), it records

* the position in the patch grid: the canvas row and column modulo the grid's stride
  (``0 .. overlap-1`` is the band two neighbouring patches share, where the min-cut seam
  runs), and whether the pixel lies in a shared band at all;
* the distance to the plain sketch's ink, in training stroke widths.

If the quilting made the fragments (cut stubs, strips continued wrongly), they crowd into
the shared bands more than the output's ink does; if the network draws them inside its
patches, their grid profile follows the ink's. Writes ``<name>.json``, ``<name>.md`` and
``<name>.png`` (profiles by grid phase and by distance, fragments against all ink;
``--name``, default ``where``).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

import numpy as np
from experiments.common import commit_line, fmt, machine_facts, markdown_table, stamp_png
from experiments.quality.fragments.run import validation_subset
from scipy import ndimage

from sketchpatch.api import Stylizer
from sketchpatch.data.procedural import STYLE_NAMES, apply_style
from sketchpatch.evaluation.defects import fragment_mask
from sketchpatch.evaluation.tables import write_json
from sketchpatch.imaging.ink import ink_mask

HERE = Path(__file__).resolve().parent
WIDTH = 6.0  # the training stroke width of the shipped models and of the truths, px
DIST_BINS = np.arange(0.0, 4.01, 0.25)  # distance to the plain ink, stroke widths


def grid_phase(shape: tuple[int, int], origin: tuple[int, int], stride: int) -> np.ndarray:
    """``(2, H, W)`` canvas row and column of every image pixel modulo ``stride``."""
    ys = (np.arange(shape[0]) - origin[0]) % stride
    xs = (np.arange(shape[1]) - origin[1]) % stride
    return np.stack(np.broadcast_arrays(ys[:, None], xs[None, :]))


def profile(style: str, sketches: dict[str, np.ndarray], context: int = 0) -> dict:
    """Counts by grid phase and by distance, all output ink against fragment pixels
    (``context``: px of canvas around each window the network also sees)."""
    model = Stylizer.from_pretrained(style, backend="eager")
    settings = model.settings(clean_paper=0, clean_detached=0, context=context)
    stride = overlap = None
    phase_ink = phase_frag = None
    dist_ink = np.zeros(len(DIST_BINS) - 1)
    dist_frag = np.zeros(len(DIST_BINS) - 1)
    band_ink = band_frag = 0
    pieces = 0
    for ink in sketches.values():
        result = model.stylize_ink(ink, settings)
        grid = result.grid
        stride, overlap = grid.stride, grid.overlap
        if phase_ink is None:
            phase_ink, phase_frag = np.zeros(stride), np.zeros(stride)
        truth = apply_style(ink, style, WIDTH, 0)
        out = ink_mask(result.styled, 0.5)
        frag = fragment_mask(result.styled, truth)
        pieces += ndimage.label(frag, structure=np.ones((3, 3), bool))[1]
        phase = grid_phase(out.shape, grid.origin, stride)
        in_band = (phase[0] < overlap) | (phase[1] < overlap)
        dist = ndimage.distance_transform_edt(~ink_mask(ink, 0.5)) / WIDTH
        for mask, counts, dists in ((out, phase_ink, dist_ink), (frag, phase_frag, dist_frag)):
            counts += np.bincount(phase[0][mask], minlength=stride)
            counts += np.bincount(phase[1][mask], minlength=stride)
            dists += np.histogram(np.clip(dist[mask], 0, DIST_BINS[-1] - 1e-6), DIST_BINS)[0]
        band_ink += int((out & in_band).sum())
        band_frag += int((frag & in_band).sum())
    total_ink, total_frag = dist_ink.sum(), dist_frag.sum()
    return {
        "stride": stride,
        "overlap": overlap,
        "sketches": len(sketches),
        "fragments": pieces,
        "fragment_px": int(total_frag),
        "ink_px": int(total_ink),
        "band_share_ink": band_ink / max(total_ink, 1),
        "band_share_fragments": band_frag / max(total_frag, 1),
        "phase_ink": phase_ink.tolist(),
        "phase_fragments": phase_frag.tolist(),
        "distance_bins_w": DIST_BINS.tolist(),
        "distance_ink": dist_ink.tolist(),
        "distance_fragments": dist_frag.tolist(),
    }


def figure(results: dict, path: Path) -> None:
    """Two panels per style: share by grid phase and by distance, ink against fragments."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = list(results["styles"])
    fig, axes = plt.subplots(len(styles), 2, figsize=(9, 2.4 * len(styles)), squeeze=False)
    for row, style in zip(axes, styles, strict=True):
        r = results["styles"][style]
        for key, label in (("ink", "all output ink"), ("fragments", "fragment pixels")):
            phase = np.asarray(r[f"phase_{key}"])
            row[0].plot(np.arange(len(phase)), phase / max(phase.sum(), 1), label=label)
            dist = np.asarray(r[f"distance_{key}"])
            centres = np.asarray(r["distance_bins_w"][:-1]) + 0.125
            row[1].plot(centres, dist / max(dist.sum(), 1), label=label)
        row[0].axvspan(0, r["overlap"] - 0.5, color="0.9")
        row[0].set_title(f"{style}: by grid phase (shaded: shared band)", fontsize=9)
        row[0].set_xlabel("canvas row / column modulo the stride, px")
        row[0].set_ylabel("share")
        row[1].set_title(f"{style}: by distance to the plain ink", fontsize=9)
        row[1].set_xlabel("stroke widths")
        row[1].set_ylabel("share")
        row[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--every", type=int, default=4, help="every n-th validation sketch")
    p.add_argument("--styles", nargs="+", default=["hatched", "beads", "barbed", "double"],
                   choices=STYLE_NAMES)  # fmt: skip
    p.add_argument("--context", type=int, default=0, help="QuiltSettings.context, px")
    p.add_argument("--name", default="where", help="stem of the files written")
    p.add_argument("--out", default=str(HERE))
    args = p.parse_args(argv)
    command = shlex.join(["python", "-m", "experiments.quality.fragments.where", *sys.argv[1:]])
    chosen = validation_subset(args.every)
    results = {"command": command, "machine": machine_facts(), "styles": {}}
    for style in args.styles:
        results["styles"][style] = profile(style, chosen, args.context)
        r = results["styles"][style]
        print(f"{style}: {r['fragments']} fragments, in shared bands "
              f"{r['band_share_fragments']:.3f} of their px vs {r['band_share_ink']:.3f} "
              "of all ink", flush=True)  # fmt: skip
    out = Path(args.out)
    write_json(results, out / f"{args.name}.json")
    rows = []
    for style, r in results["styles"].items():
        dist_f = np.asarray(r["distance_fragments"])
        dist_i = np.asarray(r["distance_ink"])
        cut = np.asarray(r["distance_bins_w"][1:]) <= 1.0
        rows.append([
            style, str(r["sketches"]), fmt(r["fragments"] / r["sketches"], 1),
            fmt(r["fragment_px"] / max(r["ink_px"], 1), 4),
            fmt(r["band_share_ink"]), fmt(r["band_share_fragments"]),
            fmt(dist_i[cut].sum() / max(dist_i.sum(), 1)),
            fmt(dist_f[cut].sum() / max(dist_f.sum(), 1)),
        ])  # fmt: skip
    headers = ["style", "sketches", "fragments / sketch", "fragment share of ink",
               "ink in shared bands", "fragment px in shared bands",
               "ink within 1 w of the plain ink", "fragment px within 1 w"]  # fmt: skip
    text = [f"Command: `{command}`", f"Commit: `{commit_line()}`", "",
            markdown_table(headers, rows)]  # fmt: skip
    (out / f"{args.name}.md").write_text("\n".join(text) + "\n")
    figure(results, out / f"{args.name}.png")
    stamp_png(out / f"{args.name}.png", command)
    print(f"wrote {args.name}.json, .md and .png into {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
