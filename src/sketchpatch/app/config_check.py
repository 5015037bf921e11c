"""Check a composed config before any work starts: types, ranges and allowed names.

One table of ``(key, rule)`` per entry point (``train`` and ``train_baseline``, ``stylize``,
``evaluate``, chosen by the config's ``task``); a key a config does not have is skipped.
The first bad value raises :class:`ConfigError` with one line naming the key, the value and
what is allowed, e.g. ``data.batch_size=-1: must be an integer >= 1``.
"""

from __future__ import annotations

from typing import Any

from omegaconf import DictConfig, OmegaConf

from sketchpatch.data.hybrid import HYBRID_RULES
from sketchpatch.inference.backend_choice import BACKENDS, require_onnxruntime
from sketchpatch.inference.limits import LIMITS, check_relations
from sketchpatch.runtime.config_utils import BOOL, ConfigError, Rule
from sketchpatch.runtime.config_utils import choice_rule as _choice
from sketchpatch.runtime.config_utils import float_rule as _float
from sketchpatch.runtime.config_utils import int_rule as _int
from sketchpatch.runtime.precision import INFERENCE_PRECISIONS, STYLIZE_PRECISIONS

# Lightning's Trainer(precision=...) names plus our ``auto`` (see sketchpatch.runtime.precision)
TRAINER_PRECISIONS = (
    "auto",
    "bf16-mixed",
    "bf16-true",
    "16-mixed",
    "16-true",
    "32-true",
    "64-true",
    "bf16",
    "16",
    "32",
    "64",
    "transformer-engine",
    "transformer-engine-float16",
)


# rules per entry point (the config's ``task``); keys a config lacks are skipped
TRAIN_RULES: dict[str, Rule] = {
    "seed": _int(0),
    "data.batch_size": _int(1),
    "data.num_workers": _int(0, choices=("auto",)),
    "data.channels": _choice("1", "3"),
    "data.max_pixels": _int(1),
    "data.mining.patch_size": _int(8),
    "data.mining.stride": _int(1),
    "data.mining.rotation_step": _float(0.001, 360),
    "data.mining.ink_min": _float(0, 1),
    "data.mining.ink_max": _float(0, 1),
    "data.mining.pad": _int(0, nullable=True),
    "data.mining.max_patches": _int(0),
    "data.hybrid.rule": _choice(*HYBRID_RULES),
    "data.hybrid.delta": _int(0),
    "data.hybrid.flip": BOOL,
    "data.hybrid.spill": _float(0, 1),
    "style.orientation": _choice("auto", "relative", "fixed"),
    "trainer.max_epochs": _int(-1, nullable=True),
    "trainer.max_steps": _int(-1),
    "trainer.log_every_n_steps": _int(1),
    "trainer.precision": _choice(*TRAINER_PRECISIONS),
    "trainer.num_nodes": _int(1),
    "trainer.limit_train_batches": _float(0, nullable=True),
    "net.generator.paper_snap": _float(0, 0.999),
    "net.generator.reach": _int(0, choices=("auto",)),
    "model.optim.lr": _float(1e-12),
    "model.optim.beta1": _float(0, 1),
    "model.optim.beta2": _float(0, 1),
    "model.schedule.n_constant": _int(0),
    "model.schedule.n_decay": _int(0),
    "model.schedule.unit": _choice("epoch", "step"),
    "model.log_images_every_n_steps": _int(1),
    "model.compile": BOOL,
    "pairing.batch_size": _int(1),
    "pairing.force": BOOL,
    "pairing.checkpoint_every_n_steps": _int(1),
    "pairing.trainer.max_epochs": _int(-1, nullable=True),
    "pairing.trainer.max_steps": _int(-1),
    "pairing.infer.batch_size": _int(1),
    "pairing.infer.precision": _choice(*INFERENCE_PRECISIONS),
    "pairing.model.optim.lr": _float(1e-12),
    "fscg.resolution": _int(16),
    "fscg.rotation_step": _float(0.001, 360),
    "fscg.fill": _float(0.01, 1),
    "fscg.batch_size": _int(1),
    "fscg.trainer.max_epochs": _int(-1, nullable=True),
    "fscg.trainer.max_steps": _int(-1),
    "preview.enabled": BOOL,
    "preview.gif": BOOL,
    "order.seed": _int(0),
}
# the quilting options and max_pixels: the table the API and the web demo check too
STYLIZE_RULES: dict[str, Rule] = {
    "device": _choice("auto", "cpu", "gpu", "cuda"),
    "compile": BOOL,
    "backend": _choice(*BACKENDS),
    "order_png": BOOL,
    "truth": BOOL,
    "progress": BOOL,
    "svg": BOOL,
    "precision": _choice(*STYLIZE_PRECISIONS),
    **{limit.key: limit.rule for limit in LIMITS.values()},
}
EVALUATE_RULES: dict[str, Rule] = {
    "metrics.style.patch": _int(1),
    "metrics.style.n_patches": _int(1),
    "metrics.style.n_projections": _int(1),
    "metrics.style.min_ink": _float(0, 1),
    "metrics.blur_sigma": _float(0),
    "metrics.seam_cut": _int(0, nullable=True),
    "outputs.cell": _int(16),
    "outputs.font_size": _int(1),
}
RULES: dict[str, dict[str, Rule]] = {
    "train": TRAIN_RULES,
    "train_baseline": TRAIN_RULES,
    "stylize": STYLIZE_RULES,
    "evaluate": EVALUATE_RULES,
}


_MISSING = object()


def _select(cfg: DictConfig, key: str) -> Any:
    """The plain value of ``key``, or ``_MISSING`` where absent, ``???`` or not resolvable
    yet (``${hydra:...}`` outside a run)."""
    try:
        if OmegaConf.is_missing(cfg, key):
            return _MISSING
        value = OmegaConf.select(cfg, key, default=_MISSING, throw_on_resolution_failure=True)
    except Exception:  # noqa: BLE001 - an interpolation only a running job can resolve
        return _MISSING
    if isinstance(value, DictConfig) or OmegaConf.is_list(value):
        return _MISSING  # a node where a value belongs: left to the code that reads it
    return value


def check_config(cfg: DictConfig, extra: dict[str, Rule] | None = None) -> None:
    """Check every key of the rules of ``cfg.task`` (:data:`RULES`) that ``cfg`` has.

    Args:
        cfg: a composed config (with or without its ``hydra`` node).
        extra: more rules, overriding the table's for the same key.

    Raises:
        ConfigError: the first bad value, as ``KEY=VALUE: must be ...``.
    """
    task = _select(cfg, "task")
    rules = {**RULES.get(str(task), TRAIN_RULES), **(extra or {})}
    for key, rule in rules.items():
        value = _select(cfg, key)
        if value is not _MISSING:
            rule.check(key, value)
    _check_relations(cfg)


def _check_onnx_backend(cfg: DictConfig) -> None:
    """``backend=onnx`` and ``precision=int8`` (stylize): onnxruntime installed, the CPU,
    float32 or int8, int8 for ST only."""
    if _select(cfg, "task") != "stylize":
        return
    backend, precision = _select(cfg, "backend"), str(_select(cfg, "precision"))
    if precision == "int8":
        if _select(cfg, "method") != "st":
            raise ConfigError("precision=int8 is for method=st (ST models on ONNX Runtime)")
        if backend not in ("auto", "onnx") or _select(cfg, "compile") is True:
            raise ConfigError(
                f"precision=int8 runs on ONNX Runtime: backend={backend} needs backend=onnx "
                "or auto (and compile=false)"
            )
    elif backend != "onnx":
        return
    require_onnxruntime()
    device = _select(cfg, "device")
    if device in ("gpu", "cuda"):
        what, fix = ("precision=int8", "precision=auto") if precision == "int8" else (
            "backend=onnx", "backend=eager")  # fmt: skip
        raise ConfigError(f"{what} runs on the CPU: device={device} needs {fix}")
    if precision == "bf16":
        raise ConfigError("backend=onnx runs float32 or int8: precision=bf16 needs backend=eager")


def _check_device(cfg: DictConfig) -> None:
    """``device=gpu`` (stylize): a GPU that torch can use (a CPU-only torch is refused)."""
    from sketchpatch.runtime.device import missing_gpu

    device = _select(cfg, "device")
    if _select(cfg, "task") != "stylize" or device is _MISSING:
        return
    problem = missing_gpu(device)
    if problem:
        raise ConfigError(f"device={device}: {problem}; use device=auto or device=cpu")


def _check_relations(cfg: DictConfig) -> None:
    """Checks between keys: ink_min below ink_max, stride at most the patch size, strip at
    most the overlap (:func:`sketchpatch.inference.limits.check_relations`), what
    ``backend=onnx`` and ``device=gpu`` need."""
    _check_onnx_backend(cfg)
    _check_device(cfg)
    if _select(cfg, "task") == "stylize":
        values = {name: _select(cfg, limit.key) for name, limit in LIMITS.items()}
        check_relations({k: v for k, v in values.items() if v is not _MISSING}, keys=True)
    ink_min, ink_max = _select(cfg, "data.mining.ink_min"), _select(cfg, "data.mining.ink_max")
    if _MISSING not in (ink_min, ink_max) and ink_min >= ink_max:
        raise ConfigError(
            f"data.mining.ink_min={ink_min}: must be below data.mining.ink_max={ink_max}"
        )
    patch, stride = _select(cfg, "data.mining.patch_size"), _select(cfg, "data.mining.stride")
    if _MISSING not in (patch, stride) and stride > patch:
        raise ConfigError(
            f"data.mining.stride={stride}: must be <= data.mining.patch_size={patch}"
        )
