"""Small helpers shared by the Hydra entry points and stages: where the configs live, plain
containers from config nodes, file-name-safe tags, the error of a bad config value and the
:class:`Rule` a value must follow."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

# absolute, so console scripts and in-process calls find it too (conf/ is no module)
CONFIG_DIR = str(Path(__file__).resolve().parents[1] / "conf")


class ConfigError(ValueError):
    """A config value of the wrong type or out of range (one-line message)."""


# longest value text an error message repeats (a longer one is cut, "..." marks the cut)
SHOWN_CHARS = 40


@dataclass(frozen=True)
class Rule:
    """What a config value may be.

    Attributes:
        kind: ``int``, ``float``, ``bool``, ``choice`` (one of ``choices``) or ``str``.
        low: smallest allowed number (inclusive), or None.
        high: largest allowed number (inclusive), or None.
        choices: allowed words; for numbers, words accepted besides a number (``auto``).
        nullable: ``null`` is allowed.
    """

    kind: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    nullable: bool = False

    def describe(self) -> str:
        """What is allowed, in words (the tail of the error message)."""
        if self.kind == "choice":
            text = "must be one of " + ", ".join(self.choices)
        elif self.kind == "bool":
            text = "must be true or false"
        elif self.kind == "str":
            text = "must be a string"
        else:
            noun = "an integer" if self.kind == "int" else "a number"
            if self.low is not None and self.high is not None:
                text = f"must be {noun} in [{_num(self.low)}, {_num(self.high)}]"
            elif self.low is not None:
                text = f"must be {noun} >= {_num(self.low)}"
            elif self.high is not None:
                text = f"must be {noun} <= {_num(self.high)}"
            else:
                text = f"must be {noun}"
            if self.choices:
                text += " or " + " or ".join(self.choices)
        return text + (" or null" if self.nullable else "")

    def accepts(self, value: Any) -> bool:
        """Whether ``value`` (a plain Python value from the config, or a numpy number) is
        allowed."""
        if value is None:
            return self.nullable
        if self.kind == "bool":
            return isinstance(value, bool)
        if self.kind == "str":
            return isinstance(value, str)
        if self.kind == "choice" or (isinstance(value, str) and self.choices):
            return str(value) in self.choices
        if isinstance(value, bool):
            return False
        if self.kind == "int" and not isinstance(value, numbers.Integral):
            return False
        if not isinstance(value, numbers.Real):
            return False
        if not isinstance(value, numbers.Integral) and not math.isfinite(value):
            return False
        low_ok = self.low is None or value >= self.low
        return low_ok and (self.high is None or value <= self.high)

    def check(self, key: str, value: Any) -> None:
        """Refuse a value this rule does not allow.

        Raises:
            ConfigError: ``KEY=VALUE: must be ...`` (:meth:`describe`).
        """
        if not self.accepts(value):
            raise ConfigError(f"{key}={shown(value)}: {self.describe()}")


def shown(value: Any) -> str:
    """A value as an error message writes it: ``null``, ``true`` / ``false``, or its text
    (cut to :data:`SHOWN_CHARS` characters)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    text = str(value) if isinstance(value, str | numbers.Number) else repr(value)
    return text if len(text) <= SHOWN_CHARS else text[: SHOWN_CHARS - 3] + "..."


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)


def int_rule(low: float | None = None, high: float | None = None, **kw: Any) -> Rule:
    """An integer in [low, high] (either end open when None); ``kw``: see :class:`Rule`."""
    return Rule("int", low, high, **kw)


def float_rule(low: float | None = None, high: float | None = None, **kw: Any) -> Rule:
    """A finite number in [low, high] (either end open when None); ``kw``: see :class:`Rule`."""
    return Rule("float", low, high, **kw)


def choice_rule(*choices: str, nullable: bool = False) -> Rule:
    """One of the words ``choices`` (or null when ``nullable``)."""
    return Rule("choice", choices=choices, nullable=nullable)


BOOL = Rule("bool")


def to_container(node: Any) -> Any:
    """A resolved plain ``dict`` of a ``DictConfig``; anything else is returned as is."""
    return OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node


def file_tag(text: str) -> str:
    """``text`` with every character but letters, digits, ``-`` and ``_`` replaced by ``_``
    (``"style"`` when empty): safe in cache file names."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text) or "style"
