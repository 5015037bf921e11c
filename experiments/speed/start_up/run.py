"""Whole ``python -m sketchpatch.stylize`` calls against translation alone, per backend.

    OMP_NUM_THREADS=1 .venv/bin/python -m experiments.speed.start_up.run \\
        [--threads 1 2] [--models double beads medium] [--size 1024]

For shipped models (``double``: ngf 32 x 6 blocks, ``beads``: ngf 16 x 3) and a randomly
initialised ngf 32 x 6 generator written with ``Stylizer.save`` (``medium``), on a ~1024 px
sketch (``experiments.speed.bench_stylize.run.sketch_of_size``), per thread count and backend
(``eager``, ``onnx`` at ``precision=32``, ``onnx`` at ``precision=int8``, ``auto``):

* two consecutive CLI calls on the same checkpoint, timed from outside (process start to
  exit; the ONNX files exist already: the shipped one, and the medium one exported before);
* the translation alone: ``Stylizer.stylize_ink`` of the same ink in a fresh process, twice,
  after the translator is built (``auto``: the backend its CLI call chose);
* per-patch cost of ONNX float32 and int8, torch bf16 and float32 (batches of 64 hybrids), in
  seconds per GFLOP, and the wall time of ``import torch``: the constants of
  ``sketchpatch.inference.backend_choice``;
* ``python -X importtime`` totals of one CLI call per backend (one thread).

Writes ``start_up.json`` beside this file.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from experiments.common import ROOT, git_commit, machine_facts

HERE = Path(__file__).resolve().parent
# (label, backend=, precision=) of each measured configuration
BACKENDS = (
    ("eager", "eager", "auto"),
    ("onnx", "onnx", "32"),
    ("onnx-int8", "onnx", "int8"),
    ("auto", "auto", "auto"),
)
MEDIUM = {"ngf": 32, "n_blocks": 6}


def env_for(threads: int) -> dict[str, str]:
    """The environment of a child process: this checkout's ``src``, ``threads`` threads."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), PYTHONPATH=str(ROOT / "src"))
    env.pop("SKETCHPATCH_BACKEND", None)
    return env


def model_args(model: str, ckpt: Path | None) -> list[str]:
    return [f"style={model}"] if ckpt is None else [f"ckpt={ckpt}"]


def cli_call(
    args: list[str], sketch: Path, backend: str, threads: int, precision: str = "auto"
) -> dict[str, Any]:
    """One ``python -m sketchpatch.stylize`` process: its seconds and, for ``auto``, what it
    chose (from its ``stylize.log``)."""
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "sketchpatch.stylize", *args, f"input={sketch}"]
        cmd += [f"output={out}", f"backend={backend}", f"precision={precision}"]
        cmd += ["progress=false"]
        start = time.perf_counter()
        subprocess.run(cmd, env=env_for(threads), check=True, capture_output=True)
        seconds = time.perf_counter() - start
        log = (Path(out) / "stylize.log").read_text()
    chosen = re.search(r"backend=auto -> (\w+(?: \(\w+\))?)", log)
    patches = re.search(r"\((\d+) patches\)", log)
    return {
        "seconds": seconds,
        "chose": chosen.group(1) if chosen else None,
        "patches": int(patches.group(1)) if patches else None,
    }


def translation_child(
    ckpt: str, sketch: str, backend: str, precision: str = "auto"
) -> dict[str, Any]:
    """In a fresh process: build the translator, then time ``stylize_ink`` twice."""
    import torch

    from sketchpatch.api import Stylizer
    from sketchpatch.data import io
    from sketchpatch.inference.sketch import QuiltSettings

    stylizer = Stylizer.from_checkpoint(ckpt, backend=backend, precision=precision)
    ink = io.read_sketch(sketch, stylizer.channels)
    settings = QuiltSettings()
    if stylizer.onnx_model is not None:
        stylizer._onnx_translator()
    else:
        stylizer._translator(stylizer.device, stylizer._autocast_dtype(stylizer.device), 64)
    times = []
    for _ in range(2):
        start = time.perf_counter()
        with torch.inference_mode():
            result = stylizer.stylize_ink(ink, settings)
        times.append(time.perf_counter() - start)
    used = stylizer.backend
    if stylizer.onnx_model is not None:
        used += f" ({stylizer.onnx_model.precision})"
    return {"seconds": times, "patches": result.info.translated, "backend": used}


def rates_child(ckpt: str) -> dict[str, Any]:
    """Seconds per GFLOP of ONNX fp32 and int8, torch bf16 and fp32 on batches of 64 hybrids."""
    import numpy as np
    import torch

    from sketchpatch.inference.stylizer import calibration_hybrids
    from sketchpatch.inference.translator import torch_translator
    from sketchpatch.models.checkpoint import load_st_generator
    from sketchpatch.runtime.onnx_backend import load_or_export

    model = load_or_export(ckpt)
    generator, _, _ = load_st_generator(ckpt)
    x = np.random.default_rng(0).random((64, 1, 64, 64), dtype=np.float32)
    translators = {
        "onnx_fp32": model.translator(),
        "onnx_int8": load_or_export(
            ckpt, precision="int8", calibrate=calibration_hybrids
        ).translator(),
        "torch_bf16": torch_translator(
            generator, autocast_dtype=torch.bfloat16, channels_last=True
        ),
        "torch_fp32": torch_translator(generator),
    }
    out: dict[str, Any] = {"gflop_per_patch": model.flops_per_patch / 1e9}
    for name, translate in translators.items():
        translate(x)  # warm-up
        best = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            translate(x)
            best = min(best, time.perf_counter() - start)
        out[f"{name}_ms_per_64"] = best * 1e3
        out[f"{name}_s_per_gflop"] = best / (64 * out["gflop_per_patch"])
    return out


def child(argv: list[str], threads: int) -> dict[str, Any]:
    """Run this module with ``argv`` in a fresh process; its JSON answer."""
    cmd = [sys.executable, "-m", "experiments.speed.start_up.run", *argv]
    env = env_for(threads)
    env["PYTHONPATH"] = f"{ROOT}{os.pathsep}{ROOT / 'src'}"
    done = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True, cwd=ROOT)
    return json.loads(done.stdout.strip().splitlines()[-1])


def import_seconds(code: str, threads: int = 1, repeats: int = 3) -> float:
    """Best wall time of ``python -c code``."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], env=env_for(threads), check=True)
        best = min(best, time.perf_counter() - start)
    return best


def importtime_total(args: list[str], sketch: Path, backend: str) -> dict[str, float]:
    """``-X importtime`` of one CLI call: the sum of top-level imports, and torch's share."""
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-X", "importtime", "-m", "sketchpatch.stylize", *args]
        cmd += [f"input={sketch}", f"output={out}", f"backend={backend}", "progress=false"]
        done = subprocess.run(cmd, env=env_for(1), check=True, capture_output=True, text=True)
    total, torch_s = 0, 0
    for line in done.stderr.splitlines():
        m = re.match(r"import time:\s+\d+ \|\s+(\d+) \| (\s*)(\S+)", line)
        if m and not m.group(2):  # top level
            total += int(m.group(1))
            torch_s += int(m.group(1)) if m.group(3) == "torch" else 0
    return {"total_s": total / 1e6, "torch_s": torch_s / 1e6}


def make_medium(path: Path) -> Path:
    """A randomly initialised ngf 32 x 6 ST checkpoint (inference-only)."""
    import torch

    from sketchpatch.api import Stylizer
    from sketchpatch.nn import ResnetGenerator

    torch.manual_seed(0)
    meta = {"generator": dict(MEDIUM), "style": "medium", "exemplar_stroke_width": 6.0}
    Stylizer(ResnetGenerator(**MEDIUM), meta).save(path)
    return path


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--models", nargs="+", default=["double", "beads", "medium"])
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:  # a fresh process for one in-process measurement
        kind, *rest = args.child
        answer = translation_child(*rest) if kind == "translate" else rates_child(*rest)
        print(json.dumps(answer))
        return answer

    from experiments.speed.bench_stylize.run import sketch_of_size

    from sketchpatch.assets import shipped_checkpoint
    from sketchpatch.data import io
    from sketchpatch.runtime.onnx_backend import load_or_export

    work = Path(tempfile.mkdtemp(prefix="start_up-"))
    sketch = work / f"sketch_{args.size}.png"
    io.write_ink(sketch, sketch_of_size(args.size))
    ckpts: dict[str, Path | None] = {name: None for name in args.models if name != "medium"}
    if "medium" in args.models:
        ckpts["medium"] = make_medium(work / "medium.ckpt")
        for precision in ("32", "int8"):  # its ONNX files, as a first call would leave them
            load_or_export(ckpts["medium"], precision=precision)
    record: dict[str, Any] = {
        "commit": git_commit(),
        "machine": machine_facts(),
        "sketch": {"size": args.size, "path": str(sketch)},
        "load_start": os.getloadavg()[0],
        "import_torch_s": import_seconds("import torch") - import_seconds("pass"),
        "models": {},
    }
    for name in args.models:
        ckpt = ckpts[name]
        path = str(shipped_checkpoint(name) if ckpt is None else ckpt)
        row: dict[str, Any] = {"rates_1_thread": child(["--child", "rates", path], 1)}
        row["importtime"] = {
            b: importtime_total(model_args(name, ckpt), sketch, b) for b in ("eager", "onnx")
        }
        for threads in args.threads:
            for label, backend, precision in BACKENDS:
                calls = [
                    cli_call(model_args(name, ckpt), sketch, backend, threads, precision)
                    for _ in range(2)
                ]
                chose = calls[-1]["chose"] or backend
                used = "eager" if chose == "torch" else chose.split(" ")[0]
                precision = {"onnx (int8)": "int8", "onnx (float32)": "32"}.get(chose, precision)
                alone = child(
                    ["--child", "translate", path, str(sketch), used, precision], threads
                )
                row[f"{label}@{threads}"] = {"cli": calls, "translation": alone}
                print(name, threads, label, json.dumps(row[f"{label}@{threads}"]), flush=True)
        record["models"][name] = row
    record["load_end"] = os.getloadavg()[0]
    (HERE / "start_up.json").write_text(json.dumps(record, indent=2))
    print(table(record))
    return record


def table(record: dict[str, Any]) -> str:
    """The README's table: second CLI call, translation alone (best of two), their ratio."""
    lines = [
        "| model | threads | backend | CLI call 1 / 2 (s) | translation alone (s) | patches "
        "| call 2 / translation |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, row in record["models"].items():
        for key, cell in row.items():
            if "@" not in key:
                continue
            backend, threads = key.split("@")
            calls = cell["cli"]
            alone = min(cell["translation"]["seconds"])
            shown = backend
            if calls[-1]["chose"]:
                shown += f" -> {calls[-1]['chose']}"
            lines.append(
                f"| {name} | {threads} | {shown} | {calls[0]['seconds']:.2f} / "
                f"{calls[1]['seconds']:.2f} | {alone:.2f} | {cell['translation']['patches']} | "
                f"{calls[1]['seconds'] / alone:.2f} |"
            )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
