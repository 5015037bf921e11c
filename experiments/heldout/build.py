"""Build the held-out plain sketches, ``src/sketchpatch/assets/heldout/``, from stroke icons.

Four permissively licensed, stroke-based SVG icon sets (fetched with ``npm pack`` and
unpacked into one folder, see ``README.md`` here) give 16 hand-picked icons each. Every icon
is restroked the way the bundled samples are drawn (black strokes of one width, 6 px, on
white, round caps and joins), fitted into a 384 x 384 px canvas with 24 px of paper beside
the ink on its longer side, rendered with resvg and written as an 8-bit greyscale PNG. A
fixed seed splits each set 8 / 8 into ``validation/`` and ``test/``; ``MANIFEST.json``
records every file's source, licence and rendering, ``LICENSES/`` the licence texts. The
build is deterministic: the same packages give the same bytes, and old files in the two
split folders are replaced.

    .venv/bin/python -m experiments.heldout.build --packages-dir /tmp/heldout-packages
"""

from __future__ import annotations

import argparse
import io
import json
import random
import re
import shutil
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from sketchpatch.data.svg_refs import render_svg

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "src" / "sketchpatch" / "assets" / "heldout"
SPLITS = ("validation", "test")
CANVAS = 384  # px, square
STROKE_PX = 6.0  # the one stroke width of every drawing, as the bundled samples
MARGIN_PX = 24  # paper between the ink's bounding box and the canvas edge (larger side)
SEED = 2024
PER_SPLIT = 8  # icons of each package in each split

SVG_NS = "http://www.w3.org/2000/svg"
ET.register_namespace("", SVG_NS)
SHAPES = {"path", "circle", "ellipse", "line", "polyline", "polygon", "rect"}
CONTAINERS = {"svg", "g"}
PAINT = ("stroke", "fill", "stroke-width", "stroke-linecap", "stroke-linejoin")


@dataclass(frozen=True)
class IconSet:
    """One npm package: where its stroke icons lie and which of them are used."""

    short: str  # the file-name prefix
    npm: str  # the package name given to npm pack
    version: str
    licence: str  # SPDX identifier
    icon_dir: str  # inside the unpacked package
    icons: tuple[str, ...]


def _names(text: str) -> tuple[str, ...]:
    return tuple(text.split())


# Drawings with several strokes, curves, junctions and long straight runs; no text, no
# near-empty or very dense icons, no filled parts.
ICON_SETS: tuple[IconSet, ...] = (
    IconSet(
        "feather",
        "feather-icons",
        "4.29.2",
        "MIT",
        "dist/icons",
        _names(
            "anchor briefcase camera clock coffee compass feather gift globe headphones "
            "home printer scissors sunrise truck umbrella"
        ),
    ),
    IconSet(
        "tabler",
        "@tabler/icons",
        "3.57.0",
        "MIT",
        "icons/outline",
        _names(
            "armchair bike building-lighthouse camera car christmas-tree helicopter home "
            "plant sailboat scissors teapot telescope tent trees windmill"
        ),
    ),
    IconSet(
        "heroicons",
        "heroicons",
        "2.2.0",
        "MIT",
        "24/outline",
        _names(
            "academic-cap beaker bug-ant building-storefront fire gift globe-americas "
            "hand-raised home-modern light-bulb megaphone paint-brush puzzle-piece "
            "rocket-launch scale scissors"
        ),
    ),
    IconSet(
        "iconoir",
        "iconoir",
        "7.12.1",
        "MIT",
        "icons/regular",
        _names(
            "airplane bicycle bonfire coffee-cup farm flower home hot-air-balloon jellyfish "
            "microscope pine-tree rocket scissor sofa tree umbrella"
        ),
    ),
)


class IconError(ValueError):
    """An icon the restroking cannot draw faithfully (text, transforms, masks...)."""


def _local(tag: str) -> str:
    return tag.rpartition("}")[2]


def find_package(packages_dir: Path, icon_set: IconSet) -> Path:
    """The unpacked package folder (holding ``package.json``) of ``icon_set``, checked to be
    the pinned version."""
    found = []
    for manifest in sorted(packages_dir.glob("**/package.json")):
        try:
            meta = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(meta, dict) and meta.get("name") == icon_set.npm:
            found.append((manifest.parent, meta.get("version")))
    if not found:
        raise SystemExit(
            f"{packages_dir}: no unpacked {icon_set.npm} (npm pack {icon_set.npm}@"
            f"{icon_set.version}, then tar xzf it there)"
        )
    exact = [folder for folder, version in found if version == icon_set.version]
    if not exact:
        versions = ", ".join(str(v) for _, v in found)
        raise SystemExit(f"{icon_set.npm}: found version {versions}, need {icon_set.version}")
    return exact[0]


def _paint(element: ET.Element, inherited: dict[str, str]) -> dict[str, str]:
    """The presentation attributes in effect on ``element`` (attributes only: no CSS)."""
    paint = dict(inherited)
    for key in PAINT:
        if key in element.attrib:
            paint[key] = element.attrib[key].strip()
    return paint


def restroke(text: str) -> tuple[ET.Element, int]:
    """The icon's SVG tree with every visible stroke black, round and of one width (set
    later), every fill off; invisible elements and filled-only shapes are removed.

    Returns:
        ``(root, dropped)``: the rewritten root element and how many shapes were dropped
        (invisible ones, ``stroke="none"``, do not count when they are unfilled too).

    Raises:
        IconError: text, images, references, masks, CSS or transforms, which the restroking
            would draw wrong or not at all.
    """
    root = ET.fromstring(text)
    if _local(root.tag) != "svg" or "viewBox" not in root.attrib:
        raise IconError("not an <svg> with a viewBox")
    dropped = 0

    def visit(parent: ET.Element, inherited: dict[str, str]) -> None:
        nonlocal dropped
        for child in list(parent):
            name = _local(child.tag)
            if name not in SHAPES | CONTAINERS:
                raise IconError(f"unsupported element <{name}>")
            if "transform" in child.attrib or "style" in child.attrib:
                raise IconError(f"<{name}> has a transform or a style attribute")
            paint = _paint(child, inherited)
            for key in (*PAINT, "class", "opacity", "stroke-opacity", "fill-opacity"):
                child.attrib.pop(key, None)
            if name in CONTAINERS:
                visit(child, paint)
                continue
            stroked = paint.get("stroke", "none") != "none"
            filled = paint.get("fill", "black") != "none"
            if filled and stroked:
                raise IconError(f"<{name}> is filled and stroked (a filled dot or area)")
            if not stroked:
                parent.remove(child)
                dropped += filled

    if "transform" in root.attrib or "style" in root.attrib:
        raise IconError("<svg> has a transform or a style attribute")
    visit(root, _paint(root, {}))
    for key in (*PAINT, "class", "width", "height", "color"):
        root.attrib.pop(key, None)
    root.attrib.update(
        {
            "fill": "none",
            "stroke": "black",
            "stroke-linecap": "round",
            "stroke-linejoin": "round",
        }
    )
    if not any(_local(e.tag) in SHAPES for e in root.iter()):
        raise IconError("nothing left to draw")
    return root, dropped


def _render(root: ET.Element, view: tuple[float, float, float, float], px: int, width: float):
    """``root`` rendered with viewBox ``view`` on a ``px`` square, strokes ``width`` units
    wide: ``(px, px)`` uint8 paper (white 255)."""
    root.set("viewBox", " ".join(f"{v:.6g}" for v in view))
    root.set("width", str(px))
    root.set("height", str(px))
    root.set("stroke-width", f"{width:.6g}")
    png = render_svg(ET.tostring(root, encoding="unicode"), folder=None)
    with Image.open(io.BytesIO(png)) as im:
        paper = np.asarray(im.convert("L"))
    if paper.shape != (px, px):
        raise IconError(f"rendered {paper.shape}, expected {(px, px)}")
    return paper


def geometry_box(root: ET.Element) -> tuple[float, float, float, float]:
    """The drawing's bounding box in user units, ``(x0, y0, x1, y1)``, measured from a
    hairline rendering at about 100 px per unit (to within about 0.02 units)."""
    x, y, w, h = (float(v) for v in re.split(r"[\s,]+", root.get("viewBox", "").strip()))
    side = max(w, h)
    pad = 0.25 * side  # geometry may stray past the icon's own viewBox
    view = (x - pad, y - pad, side + 2 * pad, side + 2 * pad)
    px = 3000
    per_px = view[2] / px
    hair = 2 * per_px
    ink = _render(root, view, px, hair) < 255
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    if rows.size == 0:
        raise IconError("hairline rendering holds no ink")
    if min(rows[0], cols[0]) == 0 or max(rows[-1], cols[-1]) == px - 1:
        raise IconError("drawing reaches far outside its viewBox")
    half = hair / 2
    return (
        view[0] + cols[0] * per_px + half,
        view[1] + rows[0] * per_px + half,
        view[0] + (cols[-1] + 1) * per_px - half,
        view[1] + (rows[-1] + 1) * per_px - half,
    )


def render_icon(text: str) -> tuple[np.ndarray, dict[str, float | int]]:
    """A stroke icon as a plain sketch: ``(CANVAS, CANVAS)`` uint8 paper (black ink on white)
    and the numbers of its rendering (scale, stroke width in user units, dropped shapes)."""
    root, dropped = restroke(text)
    x0, y0, x1, y1 = geometry_box(root)
    # The strokes reach STROKE_PX / 2 past the geometry: fit geometry + stroke in the margin.
    scale = (CANVAS - 2 * MARGIN_PX - STROKE_PX) / max(x1 - x0, y1 - y0)  # px per unit
    half = CANVAS / 2 / scale
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    width = STROKE_PX / scale
    paper = _render(root, (cx - half, cy - half, 2 * half, 2 * half), CANVAS, width)
    facts = {"scale_px_per_unit": round(scale, 4), "stroke_width_svg": round(width, 5)}
    return paper, {**facts, "dropped_filled_shapes": dropped}


def split_icons(icon_set: IconSet) -> dict[str, list[str]]:
    """The icons of one set dealt into the splits, ``PER_SPLIT`` each, by the fixed seed."""
    names = sorted(icon_set.icons)
    if len(names) != len(SPLITS) * PER_SPLIT or len(set(names)) != len(names):
        raise SystemExit(f"{icon_set.short}: need {len(SPLITS) * PER_SPLIT} distinct icons")
    random.Random(f"{SEED}:{icon_set.short}").shuffle(names)
    return {
        split: sorted(names[i * PER_SPLIT : (i + 1) * PER_SPLIT]) for i, split in enumerate(SPLITS)
    }


def licence_file(icon_set: IconSet) -> str:
    return f"LICENSES/{icon_set.npm.lstrip('@').replace('/', '-')}.txt"


def build(packages_dir: Path, out: Path = OUT) -> list[dict]:
    """Write the PNGs, ``MANIFEST.json`` and ``LICENSES/`` under ``out``; returns the
    manifest's entries."""
    entries: list[dict] = []
    images: dict[str, np.ndarray] = {}
    licences: dict[str, str] = {}
    for icon_set in ICON_SETS:
        package = find_package(packages_dir, icon_set)
        licences[licence_file(icon_set)] = (package / "LICENSE").read_text(encoding="utf-8")
        for split, names in split_icons(icon_set).items():
            for name in names:
                source = f"{icon_set.icon_dir}/{name}.svg"
                try:
                    paper, facts = render_icon((package / source).read_text(encoding="utf-8"))
                except IconError as err:
                    raise SystemExit(f"{icon_set.npm} {source}: {err}") from None
                file = f"{split}/{icon_set.short}-{name}.png"
                images[file] = paper
                entries.append(
                    {
                        "file": file,
                        "split": split,
                        "package": icon_set.npm,
                        "version": icon_set.version,
                        "licence": icon_set.licence,
                        "licence_file": licence_file(icon_set),
                        "source": source,
                        "stroke_width_px": STROKE_PX,
                        "canvas": [CANVAS, CANVAS],
                        "margin_px": MARGIN_PX,
                        **facts,
                    }
                )
    for split in SPLITS:
        shutil.rmtree(out / split, ignore_errors=True)
        (out / split).mkdir(parents=True)
    (out / "LICENSES").mkdir(parents=True, exist_ok=True)
    for file, paper in images.items():
        Image.fromarray(paper).save(out / file, format="PNG", optimize=True)
    for file, text in licences.items():
        (out / file).write_text(text, encoding="utf-8")
    manifest = {
        "description": "Held-out plain sketches: stroke icons restroked at one width",
        "protocol": "choose on validation only; report test only",
        "seed": SEED,
        "canvas": [CANVAS, CANVAS],
        "stroke_width_px": STROKE_PX,
        "margin_px": MARGIN_PX,
        "packages": [
            {"package": s.npm, "short": s.short, "version": s.version, "licence": s.licence}
            for s in ICON_SETS
        ],
        "files": sorted(entries, key=lambda e: (SPLITS.index(e["split"]), e["file"])),
    }
    (out / "MANIFEST.json").write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
    return entries


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--packages-dir",
        type=Path,
        required=True,
        help="folder holding the unpacked npm packages (any depth; found by package.json)",
    )
    parser.add_argument(
        "--out", type=Path, default=OUT, help="output folder (default: %(default)s)"
    )
    args = parser.parse_args(argv)
    entries = build(args.packages_dir, args.out)
    counts = {s: sum(e["split"] == s for e in entries) for s in SPLITS}
    print(f"wrote {len(entries)} sketches to {args.out}: {counts}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
