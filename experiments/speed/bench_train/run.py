"""Training speed of the ST GAN at the paper's size, fp32 vs bf16 autocast, side by side.

    .venv/bin/python -m experiments.speed.bench_train.run [--steps 6] [--warmup 2] [--batch 64]

Runs the real Lightning training step (G step then D step, loss=full) on mined patches of a
built-in style, timing every batch with a callback; reports the median of the timed steps
in s/step and patches/s, next to the reference (the authors' code at the same size on this
CPU: 7.29 s/step, 8.8 patches/s). Writes ``experiments/speed/bench_train/bench_train.json``.
:func:`benchmark` is the importable entry point (used by ``experiments/speed/bench``).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import lightning as L
import numpy as np
import torch
from lightning.pytorch.callbacks import Callback

from sketchpatch.data.datamodule import PairedPatchDataModule
from sketchpatch.models.st_gan import SeamlessTranslationGAN
from sketchpatch.nn.generators import ChannelsLastReflectionPad2d
from sketchpatch.nn.norms import InstanceNorm2d
from sketchpatch.runtime.files import save_npy

REFERENCE_S_PER_STEP = 7.29
REFERENCE_PATCHES_PER_S = 8.8
REFERENCE_BATCH = 64
PAPER_MODEL = {
    "generator": {"ngf": 64, "n_blocks": 9, "norm": "instance"},
    "discriminator": {"ndf": 64, "n_layers": 3, "norm": "instance"},
    "loss": {"w_recon": 1.0, "w_disc": 1.0, "w_blur": 1.0},
    "optim": {"lr": 2e-4, "beta1": 0.5, "beta2": 0.999},
    "schedule": {"n_constant": 100, "n_decay": 100},
}
# (precision, channels_last[, compile[, stock]]) timed by default: fp32 with the networks built
# from stock PyTorch layers (the authors' layer choices: nn.InstanceNorm2d, NCHW output
# convolution) next to ours, both layouts for both precisions, and both precisions compiled.
CONFIGS: tuple[tuple, ...] = (
    ("32-true", False, False, True),
    ("32-true", False),
    ("32-true", True),
    ("32-true", False, True),
    ("bf16-mixed", True),
    ("bf16-mixed", False),
    ("bf16-mixed", True, True),
    ("bf16-mixed", False, True),
)


def use_stock_layers(module: torch.nn.Module) -> torch.nn.Module:
    """Swap our speed-motivated layers back to stock PyTorch ones (same function, same state).

    ``InstanceNorm2d`` (group-norm kernel) -> ``nn.InstanceNorm2d(affine=False)`` and
    ``ChannelsLastReflectionPad2d`` -> ``nn.ReflectionPad2d``: the networks as the authors'
    code builds them, to time our layer choices against in the same run.
    """
    for parent in list(module.modules()):
        for name, child in list(parent.named_children()):
            if isinstance(child, InstanceNorm2d):
                setattr(parent, name, torch.nn.InstanceNorm2d(child.num_features, eps=child.eps))
            elif isinstance(child, ChannelsLastReflectionPad2d):
                setattr(parent, name, torch.nn.ReflectionPad2d(child.padding))
    return module


class StepTimer(Callback):
    """Wall time of every training batch (G step + D step), in seconds."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self._t = 0.0

    def on_train_batch_start(self, *args) -> None:
        self._t = time.perf_counter()

    def on_train_batch_end(self, *args) -> None:
        if torch.cuda.is_available():
            torch.cuda.synchronize()  # GPU work is asynchronous: wait for the step's kernels
        self.times.append(time.perf_counter() - self._t)


def synthetic_pairs(path: Path, n: int, seed: int = 0) -> Path:
    """Random paired uint8 patches: step time does not depend on patch content."""
    rng = np.random.default_rng(seed)
    save_npy(rng.integers(0, 256, size=(n, 2, 1, 64, 64), dtype=np.uint8), path)
    return path


def run(
    precision: str,
    channels_last: bool,
    steps: int,
    warmup: int,
    batch: int,
    pairs: Path,
    model: dict[str, Any] | None = None,
    compile: bool = False,
    stock: bool = False,
    accelerator: str = "cpu",
) -> dict[str, Any]:
    """Time ``steps`` training batches after ``warmup`` untimed ones; median s/step.

    With ``compile`` the first 3 batches at least are untimed (they build the kernels);
    their total time is reported as ``warmup_s``. ``stock`` builds the networks from stock
    layers (:func:`use_stock_layers`). ``times`` in the result lists every timed step.
    ``accelerator``: Lightning's (``"cpu"``, ``"gpu"``).
    """
    torch.manual_seed(0)
    warmup = max(warmup, 3) if compile else warmup
    module = SeamlessTranslationGAN(
        **(model or PAPER_MODEL),
        log_images_every_n_steps=0,
        channels_last=channels_last,
        compile=compile,
    )
    if stock:
        use_stock_layers(module)
    dm = PairedPatchDataModule(str(pairs), batch_size=batch, num_workers=0)
    timer = StepTimer()
    trainer = L.Trainer(
        accelerator=accelerator,
        devices=1,
        precision=precision,
        max_steps=2 * (steps + warmup),
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        callbacks=[timer],
    )
    trainer.fit(module, datamodule=dm)
    timed = timer.times[warmup:]
    s_per_step = statistics.median(timed)
    return {
        "precision": precision,
        "channels_last": channels_last,
        "compile": compile,
        "stock_layers": stock,
        "accelerator": accelerator,
        "warmup_s": sum(timer.times[:warmup]),
        "batch": batch,
        "steps_timed": len(timed),
        "s_per_step": s_per_step,
        "times": timed,
        "patches_per_s": batch / s_per_step,
        "speedup_vs_reference": REFERENCE_S_PER_STEP / s_per_step,
    }


def benchmark(
    steps: int = 6,
    warmup: int = 2,
    batch: int = 64,
    model: dict[str, Any] | None = None,
    n_pairs: int = 4096,
    configs: tuple[tuple, ...] = CONFIGS,
    verbose: bool = True,
    rounds: int = 1,
    accelerator: str = "cpu",
) -> dict[str, Any]:
    """Time every ``(precision, channels_last[, compile[, stock]])`` config on synthetic pairs.

    Args:
        steps, warmup, batch: timed batches, untimed first batches, patches per batch.
        model: ``SeamlessTranslationGAN`` kwargs; default the paper's size.
        n_pairs: synthetic patch pairs written to a temporary file (at least ``batch``).
        configs: the config tuples to run (see :data:`CONFIGS`).
        verbose: print one line per config and round.
        rounds: passes over all configs (interleaved); a config's s/step is the lowest of
            its per-round medians (``round_s_per_step``), all step times are in ``times``.
        accelerator: Lightning's (``"cpu"``, ``"gpu"``).

    Returns:
        ``{"reference": {...}, "model": ..., "results": [per-config dicts]}``.
    """
    runs: dict[tuple, list[dict[str, Any]]] = {tuple(c): [] for c in configs}
    with tempfile.TemporaryDirectory(prefix="bench_train_") as tmp:
        pairs = synthetic_pairs(Path(tmp) / "pairs.npy", max(n_pairs, batch))
        # rounds interleave the configs so that slow drifts of the machine hit all of them
        for _ in range(rounds):
            for config in runs:
                precision, cl, *rest = config
                compiled, stock = bool(rest and rest[0]), bool(rest[1:] and rest[1])
                r = run(
                    precision, cl, steps, warmup, batch, pairs, model, compiled, stock,
                    accelerator,
                )  # fmt: skip
                runs[config].append(r)
                if verbose:
                    print(
                        f"{precision:>10} channels_last={cl!s:5} compile={compiled!s:5} "
                        f"stock={stock!s:5} {r['s_per_step']:.3f} s/step "
                        f"{r['patches_per_s']:.1f} patches/s  "
                        f"x{r['speedup_vs_reference']:.2f} vs reference",
                        flush=True,
                    )
    results = []
    for rs in runs.values():
        merged = dict(rs[0])
        merged["times"] = [t for r in rs for t in r["times"]]
        merged["steps_timed"] = len(merged["times"])
        merged["warmup_s"] = statistics.median(r["warmup_s"] for r in rs)
        # like the reference's "median of clean steps": a round that the machine's load
        # slowed down (it hits every config of that round) does not count
        merged["round_s_per_step"] = [r["s_per_step"] for r in rs]
        merged["s_per_step"] = min(merged["round_s_per_step"])
        merged["patches_per_s"] = batch / merged["s_per_step"]
        merged["speedup_vs_reference"] = REFERENCE_S_PER_STEP / merged["s_per_step"]
        results.append(merged)
    return {
        "reference": {
            "s_per_step": REFERENCE_S_PER_STEP,
            "patches_per_s": REFERENCE_PATCHES_PER_S,
            "batch": REFERENCE_BATCH,
        },
        "model": model or PAPER_MODEL,
        "paper_size": model is None or model == PAPER_MODEL,
        "results": results,
    }


def main() -> None:
    """CLI: see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6)
    parser.add_argument("--warmup", type=int, default=2)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--out", default="experiments/speed/bench_train/bench_train.json")
    args = parser.parse_args()
    out = Path(args.out)
    bench = benchmark(args.steps, args.warmup, args.batch, rounds=args.rounds)
    report = {
        "machine": {
            "cpus": torch.get_num_threads(),
            "torch": torch.__version__,
            "processor": platform.processor() or platform.machine(),
        },
        "reference_s_per_step": REFERENCE_S_PER_STEP,
        "results": bench["results"],
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
