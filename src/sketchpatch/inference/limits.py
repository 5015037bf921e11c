"""The limits of every stylize option: one table for the command line, the API and the web demo.

Each option has one :class:`Limit`: its name in the API and the web's JSON (the
:class:`~sketchpatch.inference.sketch.QuiltSettings` field, or ``max_pixels``), its key in
``conf/stylize.yaml`` and the :class:`~sketchpatch.runtime.config_utils.Rule` its value
follows. The command line checks the keys before any work
(:mod:`sketchpatch.app.config_check`), ``QuiltSettings`` checks its fields when made (the
API and the web demo build one per request), so a value is accepted or refused alike
everywhere, in one message ``NAME=VALUE: must be ...`` that names the option as the caller
spelled it (``grid.overlap`` on the command line, ``overlap`` in the API).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from sketchpatch.quilting.grid import PATCH_SIZE
from sketchpatch.quilting.orders import ORDERS
from sketchpatch.quilting.quilt import SEAMS
from sketchpatch.runtime.config_utils import (
    BOOL,
    ConfigError,
    Rule,
    choice_rule,
    float_rule,
    int_rule,
)

# stroke_adjust words; anything else is an int of iterations
STROKE_MODES = ("auto", "scale", "morphology")
# stroke_output: the size of the output of a resampled sketch (stroke_adjust scale / auto)
STROKE_OUTPUTS = ("input", "training")
# most dilation / erosion iterations of stroke_adjust=N (each moves the width by ~2 px;
# stroke_adjust=scale matches larger differences)
MAX_STROKE_ITERATIONS = 10
MAX_SEED = 2**32 - 1
# most px of paper around the ink box (the canvas grows with it, whatever the sketch's size)
MAX_PAD = 1024


@dataclass(frozen=True)
class Limit:
    """One stylize option.

    Attributes:
        name: its name in the API and the web's JSON (a ``QuiltSettings`` field).
        key: its key in ``conf/stylize.yaml``.
        rule: what its value may be.
    """

    name: str
    key: str
    rule: Rule


LIMITS: dict[str, Limit] = {
    limit.name: limit
    for limit in (
        Limit("order", "order.name", choice_rule(*ORDERS)),
        Limit("seed", "order.seed", int_rule(0, MAX_SEED)),
        # overlap > 0 for quilting; at most half the patch (see PatchGrid), PATCH_SIZE here,
        # the model's own in check_relations
        Limit("overlap", "grid.overlap", int_rule(1, PATCH_SIZE // 2)),
        Limit("pad", "grid.pad", int_rule(0, MAX_PAD)),
        Limit("paste_keep", "paste_keep", float_rule(0, 1)),
        Limit("seam", "seam", choice_rule(*SEAMS)),
        Limit("strip", "grid.strip", int_rule(1, nullable=True)),  # and <= overlap
        Limit("strip_notch", "grid.strip_notch", int_rule(0, PATCH_SIZE // 2)),
        Limit("strip_along", "grid.strip_along", int_rule(0, PATCH_SIZE, choices=("auto",))),
        Limit("defer", "grid.defer", BOOL),
        Limit("context", "grid.context", int_rule(0, PATCH_SIZE // 2 - 1)),
        Limit("plain_gate", "grid.plain_gate", BOOL),
        Limit("wavefront", "wavefront", BOOL),
        Limit("max_batch", "batch", int_rule(1)),
        Limit("margins", "margins", BOOL),
        Limit("clean_paper", "clean_paper", float_rule(0, 1)),
        Limit("clean_detached", "clean_detached", float_rule(0, choices=("auto",))),
        Limit(
            "stroke_adjust",
            "stroke.adjust",
            int_rule(-MAX_STROKE_ITERATIONS, MAX_STROKE_ITERATIONS, choices=STROKE_MODES),
        ),
        Limit("stroke_output", "stroke.output", choice_rule(*STROKE_OUTPUTS)),
        Limit("seed_orientation", "seed_orientation", BOOL),
        Limit("crop", "crop.enabled", BOOL),
        Limit("crop_margin", "crop.margin", int_rule(0)),
        Limit("record_frames", "gif", BOOL),
        Limit("max_pixels", "max_pixels", int_rule(1)),
    )
}


def check_option(name: str, value: Any, keys: bool = False) -> None:
    """Refuse a value that the option ``name`` (a :data:`LIMITS` name) does not allow.

    Args:
        name: the option.
        value: its value.
        keys: name it by its ``stylize.yaml`` key in the message (the command line's).

    Raises:
        ConfigError: ``NAME=VALUE: must be ...``.
    """
    limit = LIMITS[name]
    limit.rule.check(limit.key if keys else limit.name, value)


def check_relations(
    values: Mapping[str, Any], patch_size: int | None = None, keys: bool = False
) -> None:
    """Checks between options of ``values`` (by :data:`LIMITS` name; absent ones skipped):
    ``strip`` at most ``overlap``, ``overlap`` at most half of ``patch_size`` (the model's,
    None: unknown); and ``context`` even (the network halves its input twice, so a window
    and its ring must stay a multiple of 4 px).

    Raises:
        ConfigError: the first broken relation, naming both sides (``keys``: see
            :func:`check_option`).
    """

    def spelled(name: str) -> str:
        return LIMITS[name].key if keys else name

    strip, overlap = values.get("strip"), values.get("overlap")
    if strip is not None and overlap is not None and strip > overlap:
        raise ConfigError(f"{spelled('strip')}={strip}: must be <= {spelled('overlap')}={overlap}")
    context = values.get("context")
    if context is not None and context % 2:
        raise ConfigError(f"{spelled('context')}={context}: must be even (0, 2, 4, ...)")
    if patch_size is not None and overlap is not None and 2 * overlap > patch_size:
        raise ConfigError(
            f"{spelled('overlap')}={overlap}: must be at most half the model's patch size "
            f"{patch_size}"
        )


def check_options(
    values: Mapping[str, Any], patch_size: int | None = None, keys: bool = False
) -> None:
    """Check every option of ``values`` (by :data:`LIMITS` name), then their relations.

    Raises:
        ConfigError: the first bad value (:func:`check_option`, :func:`check_relations`).
    """
    for name, value in values.items():
        check_option(name, value, keys)
    check_relations(values, patch_size, keys)
