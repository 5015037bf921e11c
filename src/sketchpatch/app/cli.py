"""Shared command-line behaviour: one exit-code contract and one error line for every command.

Exit codes (docs/errors.md, "Exit codes and errors"): 0 everything asked for was done; 1 some
items failed (each named, the others finished); 2 nothing could start (bad config, checkpoint
or paths), printed as one ``error: <message>`` line on stderr.

Three hooks give that:

* :func:`command`, around ``@hydra.main``: composes the command line's config once with
  Hydra's compose API, so an unknown key, a missing option or a syntax error is one line and
  exit 2 too (Hydra itself prints a paragraph and exits 1). With ``direct=True`` (stylize)
  a plain single run (``key=value`` overrides only) then runs the task on that composition
  itself: the checks below, then Hydra's own job runner writing what ``@hydra.main`` writes
  (``.hydra/*.yaml``, ``<task>.log``), about a second sooner than Hydra's three
  compositions; ``-m``, ``--cfg``, ``--help`` and ``hydra.*`` overrides go through Hydra;

* :class:`Preflight`, a Hydra callback (``hydra.callbacks.preflight`` in every top-level
  config), checks the composed config and the paths *before* Hydra makes the run folder, so
  a bad value or an output inside an input folder leaves nothing on disk. It also notes
  which folders the run is about to create.
* :func:`exit_on_user_error` wraps each task function: it checks the config again (sweep
  points of ``-m`` are only known there), turns user errors into the one line and exit 2,
  and removes what Hydra wrote (``.hydra/``, the job log) when the run failed before any
  output: folders the run created go entirely, a folder that existed keeps its old files.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import logging
import os
import shutil
import sys
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from sketchpatch.app.config_check import ConfigError, check_config
from sketchpatch.app.configs import register_configs
from sketchpatch.data import io
from sketchpatch.data.io import InputError, OutputError
from sketchpatch.models.checkpoint import CheckpointError
from sketchpatch.runtime.config_utils import CONFIG_DIR

F = TypeVar("F", bound=Callable[..., Any])

USER_ERRORS = (InputError, OutputError, CheckpointError, ConfigError, FileNotFoundError)
# what Hydra itself writes into a run folder before the task runs
HYDRA_FILES = (".hydra", "multirun.yaml")

EXIT_OK, EXIT_PARTIAL, EXIT_NOTHING = 0, 1, 2


def fail(message: object, code: int = EXIT_NOTHING) -> None:
    """Print ``error: <message>`` as one line on stderr and exit with ``code``."""
    print(f"error: {' '.join(str(message).split())}", file=sys.stderr, flush=True)
    sys.exit(code)


def end_process() -> None:
    """End a finished command's process at once: ``atexit`` handlers run (logging's flush
    among them) and standard streams flushed, the interpreter's teardown skipped (about
    0.07 s of a stylize call: ONNX Runtime's session and a thousand modules freed one by one).
    Only for a ``__main__`` whose work is written. Under a profiler or tracer (``python -m
    cProfile``, coverage) it returns instead: they write their results at the normal exit."""
    if sys.getprofile() is not None or sys.gettrace() is not None:
        return
    atexit._run_exitfuncs()  # what a normal exit runs first; os._exit alone would skip it
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe: nothing more to say
            stream.flush()
    os._exit(0)


# -- what a run is about to create ------------------------------------------------------------
@dataclass
class RunFolder:
    """A run folder as found before Hydra wrote into it.

    Attributes:
        path: the run folder (``hydra.run.dir``, or the sweep folder of ``-m``).
        created: the topmost folder of ``path`` that did not exist (the run creates it and
            every folder below), or None where ``path`` existed.
        before: names in ``path`` before the run, where it existed.
    """

    path: Path
    created: Path | None
    before: set[str] = field(default_factory=set)

    @classmethod
    def probe(cls, path: Path) -> RunFolder:
        """Note which part of ``path`` exists now."""
        path = Path(os.path.abspath(path))
        if path.is_dir():
            return cls(path, None, {p.name for p in path.iterdir()})
        created = path
        while not created.parent.exists() and created.parent != created:
            created = created.parent
        return cls(path, created)

    def remove_hydra_leftovers(self, current: Path) -> None:
        """Remove what Hydra wrote for the job folder ``current`` (``path`` or, in a sweep, a
        folder below it) when nothing else was written: folders this run created holding
        only ``.hydra/`` and ``*.log`` files go; a folder that existed loses only its new
        ``.hydra/`` and logs."""
        if self.created is None and current == self.path:
            for entry in self.path.iterdir() if self.path.is_dir() else ():
                if entry.name not in self.before and _is_hydra_file(entry):
                    _remove(entry)
            return
        stop = self.created if self.created is not None else self.path
        folder = current
        while folder != stop and folder.parent != stop and stop in folder.parents:
            folder = folder.parent  # the topmost folder of current this run made
        if self.created is None and folder.name in self.before:
            return
        if folder.is_dir() and _only_hydra_files(folder):
            _remove(folder)
        # the created folders above, e.g. a sweep folder holding only multirun.yaml
        top = self.created
        if top is not None and top != folder and top.is_dir() and _only_hydra_files(top):
            _remove(top)


def _remove(entry: Path) -> None:
    if entry.is_dir() and not entry.is_symlink():
        shutil.rmtree(entry, ignore_errors=True)
    else:
        entry.unlink(missing_ok=True)


def _is_hydra_file(entry: Path) -> bool:
    return entry.name in HYDRA_FILES or (entry.is_file() and entry.suffix == ".log")


def _only_hydra_files(folder: Path) -> bool:
    """Whether ``folder`` holds nothing but Hydra's files, in it or in sub-folders."""
    for entry in folder.iterdir():
        if _is_hydra_file(entry):
            continue
        if not (entry.is_dir() and not entry.is_symlink() and _only_hydra_files(entry)):
            return False
    return True


_RUN: RunFolder | None = None  # noted by Preflight, read by exit_on_user_error


def _cleanup_after_failure() -> None:
    """Remove Hydra's files of the current run (only if Preflight noted its folder)."""
    global _RUN
    run, _RUN = _RUN, None
    if run is None:
        return
    try:
        current = Path(HydraConfig.get().runtime.output_dir)
    except ValueError:  # not inside a Hydra run
        return
    if current == run.path or run.path in current.parents:
        _close_file_logs(run.path)
        run.remove_hydra_leftovers(current)


def _close_file_logs(folder: Path) -> None:
    """Detach and close the log-file handlers writing into ``folder`` (Hydra's job log)."""
    loggers = [logging.getLogger(), *logging.Logger.manager.loggerDict.values()]
    for log in loggers:
        for handler in list(getattr(log, "handlers", [])):
            in_folder = folder in Path(getattr(handler, "baseFilename", "/")).parents
            if isinstance(handler, logging.FileHandler) and in_folder:
                log.removeHandler(handler)
                handler.close()


# -- checks before anything is written --------------------------------------------------------
def _is_set(cfg: DictConfig, key: str) -> bool:
    if key not in cfg or OmegaConf.is_missing(cfg, key):
        return False
    return cfg[key] not in (None, "")


def check_output_folder(output: Path, key: str = "output") -> None:
    """Refuse an output that is not a folder, lies inside a file or cannot be written; the
    folder is made (and a folder in it) and removed again, so a place where the permission
    bits allow it but the file system does not (``/proc``, a read-only mount) is refused too.

    Raises:
        OutputError: one line naming ``key=output`` and the problem.
    """
    if output.exists() and not output.is_dir():
        raise OutputError(f"{key}={output}: is a file, not a folder; choose a folder")
    existing = output
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"{key}={output}: {existing} is a file, so no folder can be made in it")
    if not os.access(existing, os.W_OK | os.X_OK):
        what = "folder is not writable" if existing == output else f"{existing} is not writable"
        raise OutputError(f"{key}={output}: {what}; choose a folder you can write to")
    try:
        _try_to_make(output, existing)
    except OSError as err:
        raise OutputError(
            f"{key}={output}: cannot be written ({err.strerror or err}); choose a folder you "
            "can write to"
        ) from None


def _try_to_make(output: Path, existing: Path) -> None:
    """Make ``output`` (``existing``: its nearest existing folder) and a folder in it, then
    remove what was made. Raises the ``OSError`` of the first step that failed."""
    missing = [output, *output.parents][: len(output.parts) - len(existing.parts)]
    made: list[Path] = []
    try:
        for folder in reversed(missing):
            folder.mkdir()
            made.append(folder)
        os.rmdir(tempfile.mkdtemp(prefix=".sketchpatch-probe-", dir=output))
    finally:
        for folder in reversed(made):
            folder.rmdir()


def _inside(path: Path, folder: Path) -> bool:
    path, folder = path.resolve(), folder.resolve()
    return path == folder or folder in path.parents


def check_stylize_paths(cfg: DictConfig) -> None:
    """Inputs exist, the output is a writable folder, is not (inside) an input folder, and
    no output overwrites an input or another input's output.

    Raises:
        InputError: no or bad ``input=``.
        OutputError: a bad ``output=`` (never written into an input folder, never over an
            input file), or two inputs whose outputs have one name (``x.png``, ``x.jpg``).
    """
    if not _is_set(cfg, "input"):
        raise InputError("input=FILE_OR_DIR is required (a sketch file or a folder of them)")
    source = Path(str(cfg.input))
    inputs = io.list_images(source, io.SKETCH_SUFFIXES)
    output = Path(str(cfg.output)) if _is_set(cfg, "output") else None
    if output is None:
        raise OutputError("output=DIR is required (the folder the stylized sketches go to)")
    check_output_folder(output)
    if source.is_dir() and _inside(output, source):
        raise OutputError(
            f"output={output}: is inside the input folder {source}; choose a folder outside it"
        )
    from sketchpatch.inference.writer import check_outputs  # the run's own check, earlier

    extras = {key: bool(cfg.get(key, False)) for key in ("gif", "order_png", "truth", "svg")}
    check_outputs(inputs, output, **extras)


def check_train_paths(cfg: DictConfig) -> None:
    """A resume checkpoint, where given, is a file (read in full by the task)."""
    if _is_set(cfg, "ckpt_path") and not Path(str(cfg.ckpt_path)).is_file():
        raise CheckpointError(f"ckpt_path={cfg.ckpt_path}: checkpoint not found")


PATH_CHECKS: dict[str, Callable[[DictConfig], None]] = {
    "stylize": check_stylize_paths,
    "train": check_train_paths,
    "train_baseline": check_train_paths,
}


def preflight(cfg: DictConfig) -> None:
    """Every check that needs no work: config values, then the entry point's paths.

    Raises:
        ConfigError, InputError, OutputError, CheckpointError: one-line messages.
    """
    check_config(cfg)
    task = str(cfg.get("task", ""))
    if task in PATH_CHECKS:
        PATH_CHECKS[task](cfg)


class Preflight(Callback):
    """Hydra callback: :func:`preflight` before the run folder exists; exit 2 on an error."""

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        """Check a single run; note the run folder it will create."""
        self._start(config, "hydra.run.dir")

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        """Check the values shared by every sweep point; note the sweep folder."""
        self._start(config, "hydra.sweep.dir")

    @staticmethod
    def _start(config: DictConfig, dir_key: str) -> None:
        global _RUN
        _RUN = None
        try:
            preflight(config)
        except USER_ERRORS as err:
            fail(err)
        try:
            folder = OmegaConf.select(config, dir_key)
        except Exception:  # noqa: BLE001 - a folder name only the job can resolve: no note
            return
        if folder:
            _RUN = RunFolder.probe(Path(str(folder)))


# -- the task wrapper -------------------------------------------------------------------------
def exit_on_user_error(fn: F) -> F:
    """Run ``fn(cfg)`` after :func:`~sketchpatch.app.config_check.check_config`; a user error
    prints ``error: <message>``, removes Hydra's leftovers of this run and exits 2."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            if args and isinstance(args[0], DictConfig):
                check_config(args[0])
            return fn(*args, **kwargs)
        except USER_ERRORS as err:
            _cleanup_after_failure()
            fail(err)

    return wrapper  # type: ignore[return-value]


def _compose_or_exit(
    config_name: str, overrides: list[str], task: Callable[[DictConfig], Any] | None = None
) -> bool:
    """Compose ``config_name`` with ``overrides``; a composition error exits 2 in one line.

    With ``task``, run it on this composition as ``@hydra.main`` would (see
    :func:`_run_job`) and return True; else False (the caller runs Hydra)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    if GlobalHydra.instance().is_initialized():  # inside another Hydra app: leave it be
        return False
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3", job_name=config_name):
        try:
            if task is None:
                cfg = compose(config_name, overrides=overrides)
            else:  # hydra.mode=RUN: as @hydra.main records a single run
                cfg = compose(config_name, [*overrides, "hydra.mode=RUN"], True)
        except (HydraException, OmegaConfBaseException) as err:
            lines = [ln.strip() for ln in str(err).splitlines() if ln.strip()][:12]
            if err.__cause__ is not None:
                lines += [ln.strip() for ln in str(err.__cause__).splitlines() if ln.strip()][:1]
            fail("bad command line: " + " ".join(lines))
        if task is None:
            return False
        _run_job(task, cfg)
    return True


class JobCallbacks:
    """The ``hydra.callbacks`` of a composed config, instantiated and told of one run's
    events in Hydra's order (start hooks in config order, end hooks reversed; an exception
    in a hook is a warning, as in Hydra), through Hydra's public API only."""

    def __init__(self, cfg: DictConfig) -> None:
        from hydra.utils import instantiate
        from omegaconf import OmegaConf

        found = OmegaConf.select(cfg, "hydra.callbacks") or {}
        self.callbacks = [instantiate(params) for params in found.values()]

    def _notify(self, hook: str, reverse: bool = False, **kwargs: Any) -> None:
        for callback in reversed(self.callbacks) if reverse else self.callbacks:
            method = getattr(callback, hook, None)
            if method is None:
                continue
            try:
                method(**kwargs)
            except Exception as err:  # noqa: BLE001 - Hydra's rule: a hook never stops a run
                warnings.warn(
                    f"Callback {type(callback).__name__}.{hook} raised "
                    f"{type(err).__name__}: {err}",
                    stacklevel=2,
                )

    def on_run_start(self, **kwargs: Any) -> None:
        self._notify("on_run_start", **kwargs)

    def on_run_end(self, **kwargs: Any) -> None:
        self._notify("on_run_end", reverse=True, **kwargs)

    def on_job_start(self, **kwargs: Any) -> None:
        self._notify("on_job_start", **kwargs)

    def on_job_end(self, **kwargs: Any) -> None:
        self._notify("on_job_end", reverse=True, **kwargs)


def _run_job(task: Callable[[DictConfig], Any], cfg: DictConfig) -> None:
    """What ``@hydra.main`` does for a single run, on a composed config (with its ``hydra``
    node): the :class:`Preflight` checks, then Hydra's job runner (run folder,
    ``.hydra/config.yaml``, ``hydra.yaml``, ``overrides.yaml``, the job log, callbacks)."""
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.utils import run_job
    from hydra.types import HydraContext

    name = cfg.hydra.job.config_name
    callbacks = JobCallbacks(cfg)  # hydra.callbacks: Preflight checks here, exit 2 on an error
    callbacks.on_run_start(config=cfg, config_name=name)
    loader = GlobalHydra.instance().config_loader()
    context = HydraContext(config_loader=loader, callbacks=callbacks)  # type: ignore[arg-type]
    ret = run_job(task, cfg, "hydra.run.dir", None, hydra_context=context)
    callbacks.on_run_end(config=cfg, config_name=name, job_return=ret)
    _ = ret.return_value  # re-raises what the task raised


def _plain_run(overrides: list[str]) -> bool:
    """Whether the command line is a single run with ``key=value`` overrides only (no flag,
    no ``hydra.*`` / ``hydra/*`` override)."""
    return not any(
        a.startswith("-") or a.lstrip("+~").startswith(("hydra.", "hydra/", "hydra="))
        for a in overrides
    )


def command(config_name: str, direct: bool = False) -> Callable[[F], F]:
    """Decorate a ``@hydra.main`` function: compose its command line first (see
    :func:`_compose_or_exit`). Skipped for Hydra's flags (``-m``, ``--cfg``, ``--help``, ...),
    which Hydra handles itself; sweeps are checked per point by :func:`exit_on_user_error`.

    Args:
        config_name: the entry point's config.
        direct: run a plain single run (:func:`_plain_run`) on that one composition, without
            ``@hydra.main`` (the task is the function ``@hydra.main`` wraps).
    """
    register_configs()  # the code's defaults as config nodes, before any composition

    def decorate(hydra_main: F) -> F:
        task = getattr(hydra_main, "__wrapped__", None) if direct else None

        @functools.wraps(hydra_main)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            overrides = sys.argv[1:]
            if not args and not any(a.startswith("-") for a in overrides):
                run = task if task is not None and _plain_run(overrides) else None
                if _compose_or_exit(config_name, overrides, run):
                    return None
            return hydra_main(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return decorate
