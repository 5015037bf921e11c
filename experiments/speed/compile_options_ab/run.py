"""Per-forward cost of the compiled generator under two sets of compile options, interleaved.

    .venv/bin/python -m experiments.speed.compile_options_ab.run [--sizes 1 4 9] [--rounds 40]

Both variants compile the paper-size generator (bf16 autocast, channels-last, frozen
weights) in one process and are timed call for call, alternating, so that the machine's
slow and fast minutes hit both alike:

- ``default``: torch.compile's own guards (every module attribute and parameter checked on
  each call) and inductor's Python wrapper;
- ``translator``: what :func:`sketchpatch.inference.translator.torch_translator` uses
  (``compiled_guard_options``: guards on the input tensors only; ``COMPILED_INDUCTOR_CONFIG``:
  the C++ wrapper). Both freeze the weights.

Each variant is a subclass with its own ``forward`` code object, so dynamo keeps their graphs
apart. Writes ``compile_options_ab.json`` beside this script and prints median / min ms.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch
import torch._inductor.config as inductor_config

from sketchpatch.inference.translator import COMPILED_INDUCTOR_CONFIG, compiled_guard_options
from sketchpatch.nn import ResnetGenerator


class DefaultGuards(ResnetGenerator):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return super().forward(x)


class InputGuards(ResnetGenerator):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return super().forward(x)


def main() -> None:
    """CLI: see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 4, 9])
    parser.add_argument("--rounds", type=int, default=40)
    parser.add_argument(
        "--out", default="experiments/speed/compile_options_ab/compile_options_ab.json"
    )
    args = parser.parse_args()
    torch.set_num_threads(2)
    torch.manual_seed(0)
    torch._dynamo.config.cache_size_limit = 64
    state = ResnetGenerator(1, 1, ngf=64, n_blocks=9).state_dict()
    translator_config = {k: v for k, v in COMPILED_INDUCTOR_CONFIG.items() if k != "freezing"}
    variants = {
        "default": (DefaultGuards, None, {}),
        "translator": (InputGuards, compiled_guard_options(), translator_config),
    }
    inputs = {
        b: torch.randn(b, 1, 64, 64).contiguous(memory_format=torch.channels_last)
        for b in args.sizes
    }
    compiled, build_s = {}, {}
    with torch.inference_mode(), torch.autocast("cpu", dtype=torch.bfloat16):
        for name, (cls, options, config) in variants.items():
            net = cls(1, 1, ngf=64, n_blocks=9).eval()
            net.load_state_dict(state)
            net = net.to(memory_format=torch.channels_last)
            fn = torch.compile(net, dynamic=False, options=options)
            start = time.perf_counter()
            with inductor_config.patch(freezing=True, **config):
                for x in inputs.values():
                    fn(x)
            build_s[name] = time.perf_counter() - start
            compiled[name] = (fn, config)
        times: dict[str, dict[int, list[float]]] = {n: {b: [] for b in inputs} for n in compiled}
        for _ in range(args.rounds):
            for b, x in inputs.items():
                for name, (fn, config) in compiled.items():
                    with inductor_config.patch(freezing=True, **config):
                        start = time.perf_counter()
                        fn(x)
                        times[name][b].append(time.perf_counter() - start)
    rows = []
    for b in inputs:
        row = {"batch": b}
        for name in compiled:
            ts = sorted(times[name][b])
            row[name] = {"median_ms": 1e3 * ts[len(ts) // 2], "min_ms": 1e3 * ts[0]}
        row["saved_ms"] = row["default"]["median_ms"] - row["translator"]["median_ms"]
        rows.append(row)
        print(
            f"batch {b:3d}: default {row['default']['median_ms']:.2f} ms, "
            f"translator {row['translator']['median_ms']:.2f} ms (median of {args.rounds}), "
            f"saved {row['saved_ms']:.2f} ms",
            flush=True,
        )
    report = {"torch": torch.__version__, "build_s": build_s, "rounds": args.rounds, "rows": rows}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(report, indent=2))
    print(f"graph building: {build_s}; wrote {args.out}")


if __name__ == "__main__":
    main()
