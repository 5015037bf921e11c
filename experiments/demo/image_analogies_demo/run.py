"""Image Analogies demo on synthetic strokes: writes image_analogies_demo.png
beside this script.

A is a 400 x 400 drawing of thick antialiased lines and circles, A' the same strokes rendered
as a wide band with an outline and diagonal hatching inside, B a different 512 x 512 drawing.
Run: ``python -m experiments.demo.image_analogies_demo.run`` (prints the wall time of the
synthesis; a ``make figures`` step: no training, about 10 CPU-s). The figure is
stamped with the commit and the command.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from experiments.common import command_line, stamp_png
from PIL import Image
from scipy.ndimage import distance_transform_edt
from skimage.draw import bezier_curve, circle_perimeter, line

from sketchpatch.baselines.image_analogies import image_analogies
from sketchpatch.imaging.ink import to_paper

FIGURE = Path(__file__).resolve().parent / "image_analogies_demo.png"
MODULE = "experiments.demo.image_analogies_demo.run"


def centrelines(size: int, n_lines: int, n_circles: int, n_curves: int, seed: int) -> np.ndarray:
    """Random one-pixel centrelines (lines, circles, quadratic curves), ``(size, size)`` bool."""
    rng = np.random.default_rng(seed)
    mask = np.zeros((size, size), dtype=bool)
    margin = size // 10
    lo, hi = margin, size - margin
    for _ in range(n_lines):
        r0, c0, r1, c1 = rng.integers(lo, hi, size=4)
        rr, cc = line(r0, c0, r1, c1)
        mask[rr, cc] = True
    for _ in range(n_circles):
        rad = int(rng.integers(size // 16, size // 6))
        r0, c0 = rng.integers(lo + rad, hi - rad, size=2)
        rr, cc = circle_perimeter(r0, c0, rad, shape=mask.shape)
        mask[rr, cc] = True
    for _ in range(n_curves):
        pts = rng.integers(lo, hi, size=6)
        rr, cc = bezier_curve(*pts, weight=1.0, shape=mask.shape)
        mask[rr, cc] = True
    return mask


def render_pair(
    centre: np.ndarray, radius: float = 2.0, band: float = 6.0, period: float = 5.0
) -> tuple[np.ndarray, np.ndarray]:
    """Plain strokes and their hatched-band style, both ``(1, H, W)`` float32 ink."""
    dist = distance_transform_edt(~centre)
    plain = np.clip(radius + 0.5 - dist, 0.0, 1.0)
    yy, xx = np.mgrid[0 : centre.shape[0], 0 : centre.shape[1]]
    phase = np.mod((xx + yy) / np.sqrt(2.0), period)
    hatch = np.clip(1.5 - np.abs(phase - period / 2.0) * 1.5, 0.0, 1.0)
    inside = np.clip(band - 0.5 - dist, 0.0, 1.0)
    outline = np.clip(1.0 - np.abs(dist - band), 0.0, 1.0)
    styled = np.maximum(outline, inside * hatch)
    return plain[None].astype(np.float32), styled[None].astype(np.float32)


def main(argv: list[str] | None = None) -> None:
    """Parse ``argv``, synthesize B', write and stamp the four-tile figure."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--size-a", type=int, default=400)
    parser.add_argument("--size-b", type=int, default=512)
    parser.add_argument("--search", default="kdtree")
    parser.add_argument("--levels", type=int, default=3)
    parser.add_argument("--out", type=Path, default=FIGURE)
    args = parser.parse_args(argv)

    a, a_styled = render_pair(centrelines(args.size_a, 6, 4, 3, seed=1))
    b, _ = render_pair(centrelines(args.size_b, 7, 5, 4, seed=2))

    def progress(level: int, fraction: float) -> None:
        if fraction >= 1.0:
            print(f"  level {level} done after {time.perf_counter() - start:.1f} s", flush=True)

    start = time.perf_counter()
    b_styled = image_analogies(
        a, a_styled, b, levels=args.levels, search=args.search, seed=0, progress=progress
    )
    print(
        f"image_analogies: A {a.shape[1:]} -> B {b.shape[1:]}, {args.levels} levels, "
        f"search={args.search}: {time.perf_counter() - start:.1f} s"
    )

    h = max(args.size_a, args.size_b)
    tiles = []
    for img in (a, a_styled, b, b_styled):
        tile = np.full((h, img.shape[2]), 255, dtype=np.uint8)
        tile[: img.shape[1]] = to_paper(img)
        tiles.extend([tile, np.full((h, 8), 128, dtype=np.uint8)])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.concatenate(tiles[:-1], axis=1)).save(args.out)
    stamp_png(args.out, command_line(MODULE, argv))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
