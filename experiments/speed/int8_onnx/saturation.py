"""int8 saturation on CPUs without VNNI: full-range against 7-bit weights, on the shipped models.

    OMP_NUM_THREADS=1 .venv/bin/python -m experiments.speed.int8_onnx.saturation [--styles ...]

Per shipped style: the float32 ONNX file is quantized twice from the same calibration hybrids,
once with full-range int8 weights (``reduce_range`` off, how the files were made before) and
once in :data:`sketchpatch.runtime.onnx_int8.INT8_FORMAT` (7-bit weights, what is shipped
now). Each file is checked in numpy (:func:`~sketchpatch.runtime.onnx_int8.worst_pair_sum`;
the share of the first convolution's outputs that the int16 pair saturation changes on the
calibration hybrids) and run on this CPU on the house sample (BFS, default stitching): GT
SSIM, SSIM to the float32 output, seconds. On a CPU with VNNI both files run unsaturated; on
one without, the full-range file is what the saturation damages. Writes ``saturation.json``
beside this file (``--out`` elsewhere) and prints a Markdown table.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from experiments.common import git_commit, machine_facts, markdown_table

from sketchpatch.assets import shipped_checkpoint
from sketchpatch.data.procedural import apply_style, sample_sketches
from sketchpatch.evaluation.metrics import ground_truth_similarity
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.stylizer import Stylizer, calibration_hybrids
from sketchpatch.runtime import onnx_int8
from sketchpatch.runtime.onnx_backend import load_or_export, open_onnx

HERE = Path(__file__).resolve().parent
STYLES = ("double", "hatched", "beads", "barbed")


def measure(style: str) -> dict[str, Any]:
    """One style's row: per variant (fp32, int8 full-range, int8 7-bit) its scores."""
    fp32 = load_or_export(shipped_checkpoint(style))
    hybrids = calibration_hybrids(fp32)
    files = {
        "int8_full": onnx_int8.quantize_bytes(
            fp32, fp32.path.read_bytes(), hybrids, reduce_range=False
        ),
        "int8_7bit": onnx_int8.quantize_bytes(fp32, fp32.path.read_bytes(), hybrids),
    }
    models = {"fp32": fp32, **{k: open_onnx(v) for k, v in files.items()}}
    sketch = sample_sketches()["house"]
    truth = apply_style(sketch, style, 6.0, 0)
    width = float(fp32.meta["exemplar_stroke_width"])
    row: dict[str, Any] = {}
    outs = {}
    for name, model in models.items():
        start = time.perf_counter()
        meta = {**model.meta, "exemplar_stroke_width": width}
        engine = Stylizer(None, meta, backend="onnx", onnx_model=model)
        outs[name] = engine.stylize_ink(sketch, QuiltSettings()).styled
        entry = {
            "seconds": time.perf_counter() - start,
            "gt_ssim": ground_truth_similarity(outs[name], truth)["ssim"],
        }
        if name in files:
            weights = onnx_int8.conv_weights(files[name]).values()
            entry["worst_pair_sum"] = max(onnx_int8.worst_pair_sum(w) for w in weights)
            entry["first_conv_saturated"] = onnx_int8.first_conv_saturation(files[name], hybrids)
            entry["ssim_to_fp32"] = ground_truth_similarity(outs[name], outs["fp32"])["ssim"]
        row[name] = entry
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--styles", nargs="+", default=list(STYLES))
    parser.add_argument("--out", type=Path, default=HERE / "saturation.json")
    args = parser.parse_args()
    rows = {style: measure(style) for style in args.styles}
    record = {"machine": machine_facts(), "commit": git_commit(), "styles": rows}
    args.out.write_text(json.dumps(record, indent=1))
    table = []
    for style, row in rows.items():
        for name in ("fp32", "int8_full", "int8_7bit"):
            e = row[name]
            table.append(
                [
                    style,
                    name,
                    f"{e['gt_ssim']:.3f}",
                    f"{e['ssim_to_fp32']:.3f}" if "ssim_to_fp32" in e else "-",
                    str(e.get("worst_pair_sum", "-")),
                    f"{e['first_conv_saturated']:.3f}" if "first_conv_saturated" in e else "-",
                    f"{e['seconds']:.2f}",
                ]
            )
    headers = ["style", "file", "GT SSIM", "SSIM to fp32", "worst pair", "1st conv sat.", "s"]
    print(markdown_table(headers, table))


if __name__ == "__main__":
    main()
