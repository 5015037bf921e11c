"""Shared command-line behaviour: bad input -> one clear line on stderr, exit code 2."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Any, TypeVar

from sketchpatch.data.io import InputError
from sketchpatch.models.checkpoint import CheckpointError

F = TypeVar("F", bound=Callable[..., Any])

USER_ERRORS = (InputError, CheckpointError, FileNotFoundError)


def exit_on_user_error(fn: F) -> F:
    """Run ``fn``; an input / checkpoint error prints ``error: <message>`` and exits 2."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except USER_ERRORS as err:
            print(f"error: {err}", file=sys.stderr)
            sys.exit(2)

    return wrapper  # type: ignore[return-value]
