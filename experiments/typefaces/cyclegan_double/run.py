"""A decorated typeface learned without pairs, against a plain typeface, on the CPU.

    .venv/bin/python -m experiments.typefaces.cyclegan_double.run [--style double] [--out DIR]

1. The *styled* typeface: the 36 glyphs A-Z, 0-9 of a sans-serif font (DejaVu Sans when the
   system has it, else Pillow's bundled Aileron) decorated with a built-in style along their
   centre lines, written as PNGs. Only these images go into training: the model never sees
   which plain glyph each one came from.
2. ``python -m sketchpatch.train style=unpaired style.styled=<glyph folder> plain=typeface``
   (Pillow's Aileron glyphs, scaled to match the styled stroke body) with
   ``experiment=demo``: mining, patch CycleGAN, pairing and ST, each stage cached.
3. Stylize the bundled sample sketches in BFS order and score them against the ground truth
   (the same decoration applied to each sketch) with ``python -m sketchpatch.evaluate``.

Every step is printed as a command line before it runs.

``--grids`` (a ``make figures`` step) trains nothing: it renders the two glyph grids of step 1
again and writes the README's copies beside this file (``styled_grid.png``,
``plain_grid.png``: the run's grids shrunk to a third, Lanczos, as they were committed).
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from experiments.common import command_line, stamp_png
from PIL import Image

from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import STYLE_NAMES, apply_style, sample_sketches
from sketchpatch.data.typeface import glyph_grid, render_glyphs

DEJAVU = Path("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
HERE = Path(__file__).resolve().parent
MODULE = "experiments.typefaces.cyclegan_double.run"
README_SCALE = 3  # the README's grids: the run's, shrunk by this factor


def run(args: list[str]) -> None:
    print("$", shlex.join(args), flush=True)
    subprocess.run(args, check=True)


def glyphs(style: str, stroke_width: float) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """The 36 glyphs rendered (DejaVu Sans, else Aileron) and decorated with ``style``:
    ``({char: (1, H, W) plain ink}, {char: styled ink})``."""
    font = DEJAVU if DEJAVU.exists() else None
    plain = render_glyphs(font, canvas=320, cap_height=200)
    styled = {
        c: apply_style(g, style, stroke_width=stroke_width, seed=i)
        for i, (c, g) in enumerate(plain.items())
    }
    return plain, styled


def decorated_glyphs(style: str, stroke_width: float, out: Path) -> dict[str, np.ndarray]:
    """Render, decorate and write the 36 glyphs to ``out`` and their grids beside it
    (``styled_grid.png``, ``plain_grid.png``); returns ``{char: (1, H, W) styled ink}``."""
    plain, styled = glyphs(style, stroke_width)
    for c, ink in styled.items():
        write_ink(out / f"{c}.png", ink)
    write_ink(out.parent / "styled_grid.png", glyph_grid(styled))
    write_ink(out.parent / "plain_grid.png", glyph_grid(plain))
    return styled


def readme_grids(style: str, stroke_width: float, command: str, folder: Path = HERE) -> list[Path]:
    """The README's ``styled_grid.png`` and ``plain_grid.png`` in ``folder``: the grids that
    :func:`decorated_glyphs` writes, shrunk by :data:`README_SCALE`, stamped with
    ``command``; their paths. Without DejaVu Sans the glyphs would be another font: refused."""
    if not DEJAVU.exists():
        raise SystemExit(f"{DEJAVU} is missing: the grids would show Aileron instead")
    paths = []
    with tempfile.TemporaryDirectory() as tmp:
        decorated_glyphs(style, stroke_width, Path(tmp) / "styled")
        for name in ("styled_grid.png", "plain_grid.png"):
            with Image.open(Path(tmp) / name) as im:
                size = (im.width // README_SCALE, im.height // README_SCALE)
                im.resize(size, Image.Resampling.LANCZOS).save(folder / name)
            stamp_png(folder / name, command)
            paths.append(folder / name)
    return paths


def main(argv: list[str] | None = None) -> None:
    """Parse ``argv``; write the README's grids (``--grids``) or run the whole experiment."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--style", default="double", choices=STYLE_NAMES)
    parser.add_argument("--stroke-width", type=float, default=8.0)
    parser.add_argument("--out", default="outputs/cyclegan_double")
    parser.add_argument("--max-patches", type=int, default=30000)
    parser.add_argument("--overrides", nargs="*", default=[], help="extra training overrides")
    parser.add_argument(
        "--grids", action="store_true", help="only the README's glyph grids (no training)"
    )
    args = parser.parse_args(argv)
    if args.grids:
        for path in readme_grids(args.style, args.stroke_width, command_line(MODULE, argv)):
            print(path)
        return
    out = Path(args.out).resolve()
    py = sys.executable
    start = time.perf_counter()

    decorated_glyphs(args.style, args.stroke_width, out / "styled")
    train_dir = out / "train"
    run(
        [
            py,
            "-m",
            "sketchpatch.train",
            "style=unpaired",
            f"style.styled={out / 'styled'}",
            f"style.name=glyphs-{args.style}",
            "plain=typeface",
            "experiment=demo",
            f"data.mining.max_patches={args.max_patches}",
            f"paths.cache_dir={out / 'cache'}",
            f"hydra.run.dir={train_dir}",
            *args.overrides,
        ]
    )

    sketches, truth = out / "sketches", out / "truth"
    for i, (name, ink) in enumerate(sample_sketches().items()):
        write_ink(sketches / f"{name}.png", ink)
        write_ink(truth / f"{name}.png", apply_style(ink, args.style, seed=i))
    stylized = out / "stylized"
    run(
        [
            py,
            "-m",
            "sketchpatch.stylize",
            f"ckpt={train_dir / 'checkpoints' / 'last.ckpt'}",
            f"input={sketches}",
            f"output={stylized}",
            "order=bfs",
            "stroke.adjust=auto",
            "gif=true",
            "progress=false",
        ]
    )
    run(
        [
            py,
            "-m",
            "sketchpatch.evaluate",
            f"run={stylized}",
            f"truth={truth}",
            f"exemplar={out / 'styled_grid.png'}",
        ]
    )
    print(f"\nfinished in {time.perf_counter() - start:.0f} s; results in {out}")


if __name__ == "__main__":
    main()
