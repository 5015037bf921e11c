"""Whole ``python -m sketchpatch.stylize`` calls against translation alone, per backend.

    OMP_NUM_THREADS=1 .venv/bin/python -m experiments.speed.aot_backend.run \\
        --ckpt CKPT --sketch SKETCH.png [--base-src OLD/src] [--rounds 2]

Each round runs, for every backend (and, with ``--base-src``, the code of an older commit
whose CLI runs through ``Trainer.predict``), two consecutive CLI calls on the same checkpoint
and sketch, timed from outside (process start to exit); then the translation alone in this
process (``Stylizer.stylize_ink`` of the same ink, twice, after the translator is built). The
AOT package is built once before the first round (its time is recorded too). Writes
``cli_calls.json`` beside this file. Copy the checkpoint somewhere writable first: AOT
packages are cached beside it.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from experiments.common import git_commit, machine_facts

HERE = Path(__file__).resolve().parent
BACKENDS = ("eager", "aot")


def cli_call(ckpt: str, sketch: str, backend: str, src: str | None = None) -> float:
    """Seconds of one ``python -m sketchpatch.stylize`` process, start to exit."""
    env = dict(os.environ, SKETCHPATCH_BACKEND=backend)
    if src is not None:
        env["PYTHONPATH"] = src
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "sketchpatch.stylize", f"ckpt={ckpt}", f"input={sketch}"]
        cmd += [f"output={out}", "progress=false"]
        start = time.perf_counter()
        subprocess.run(cmd, env=env, check=True, capture_output=True)
        return time.perf_counter() - start


def translation_alone(ckpt: str, sketch: str, backend: str, repeats: int = 2) -> list[float]:
    """Seconds of ``Stylizer.stylize_ink`` on the sketch, translator already built."""
    import torch

    from sketchpatch.api import Stylizer
    from sketchpatch.data import io
    from sketchpatch.inference.sketch import QuiltSettings

    stylizer = Stylizer.from_checkpoint(ckpt, backend=backend)
    ink = io.read_sketch(sketch, stylizer.channels)
    settings = QuiltSettings()
    stylizer._translator(stylizer.device, stylizer._autocast_dtype(stylizer.device), 64)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        with torch.inference_mode():
            stylizer.stylize_ink(ink, settings)
        times.append(time.perf_counter() - start)
    return times


def load() -> float:
    return os.getloadavg()[0]


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ckpt", required=True)
    parser.add_argument("--sketch", required=True)
    parser.add_argument("--base-src", help="src/ of an older commit (Trainer-based CLI)")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args(argv)
    record: dict[str, Any] = {
        "commit": git_commit(),
        "machine": machine_facts(),
        "threads": os.environ.get("OMP_NUM_THREADS"),
        "ckpt": args.ckpt,
        "sketch": args.sketch,
    }
    start, before = time.perf_counter(), load()
    cli_call(args.ckpt, args.sketch, "aot")  # builds the package if missing
    record["aot_first_call"] = {"seconds": time.perf_counter() - start, "load": before}
    rounds = []
    for _ in range(args.rounds):
        row: dict[str, Any] = {"load_start": load()}
        if args.base_src:
            row["cli_base_eager"] = [cli_call(args.ckpt, args.sketch, "eager", args.base_src)]
            row["cli_base_eager"].append(cli_call(args.ckpt, args.sketch, "eager", args.base_src))
        for backend in BACKENDS:
            row[f"cli_{backend}"] = [cli_call(args.ckpt, args.sketch, backend) for _ in range(2)]
            row[f"translation_{backend}"] = translation_alone(args.ckpt, args.sketch, backend)
        row["load_end"] = load()
        rounds.append(row)
        print(json.dumps(row), flush=True)
    record["rounds"] = rounds
    (HERE / "cli_calls.json").write_text(json.dumps(record, indent=2))
    return record


if __name__ == "__main__":
    main()
