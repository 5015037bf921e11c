"""Config nodes made from the code's own defaults and stored in Hydra's ConfigStore, so that
each default has one home: the stylization settings of ``conf/stylize.yaml`` come from the
fields of :class:`~sketchpatch.inference.sketch.QuiltSettings` (and ``max_pixels`` from
:data:`sketchpatch.data.io.DEFAULT_MAX_PIXELS`, for ``data.max_pixels`` too), under the keys
of :data:`sketchpatch.inference.limits.LIMITS`; the YAML lists the node first in its
defaults and holds no copy of the numbers.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from hydra.core.config_store import ConfigStore

from sketchpatch.data.io import DEFAULT_MAX_PIXELS
from sketchpatch.inference.limits import LIMITS
from sketchpatch.inference.sketch import QuiltSettings

STYLIZE_DEFAULTS = "stylize_defaults"  # the node's name in conf/stylize.yaml's defaults list
DATA_DEFAULTS = "data_defaults"  # in conf/data/default.yaml's (``data.max_pixels``)
# chosen by the order group (conf/order/*.yaml), not by this node
FROM_GROUPS = ("order", "seed")


def stylize_defaults() -> dict[str, Any]:
    """``conf/stylize.yaml``'s stylization settings as a nested dict of their defaults, e.g.
    ``{"grid": {"overlap": 16, "pad": 40, "strip": None}, "paste_keep": 0.5, ...}``."""
    defaults = {f.name: f.default for f in fields(QuiltSettings)}
    defaults["max_pixels"] = DEFAULT_MAX_PIXELS
    node: dict[str, Any] = {}
    for name, limit in LIMITS.items():
        if name in FROM_GROUPS:
            continue
        *parents, leaf = limit.key.split(".")
        target = node
        for part in parents:
            target = target.setdefault(part, {})
        target[leaf] = defaults[name]
    return node


def register_configs() -> None:
    """Store :func:`stylize_defaults` and the data group's ``max_pixels`` in Hydra's
    ConfigStore (idempotent); call before any composition (every entry point's
    :func:`sketchpatch.app.cli.command` does)."""
    store = ConfigStore.instance()
    store.store(name=STYLIZE_DEFAULTS, node=stylize_defaults())
    store.store(name=DATA_DEFAULTS, node={"max_pixels": DEFAULT_MAX_PIXELS})
