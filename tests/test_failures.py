"""Every failure says so (docs/errors.md, "Exit codes and errors"): for each bad input or
fault, the exit code, the one ``error:`` line and exactly what is left on disk.

The commands run in-process through their ``main()`` (the Hydra entry point with
``sys.argv`` set), which is what ``python -m sketchpatch.<command>`` runs; one subprocess
checks that the exit code and stderr line are the same from a shell.
"""

from __future__ import annotations

import json
import os
import pickle
import signal
import struct
import subprocess
import sys
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
import torch
from PIL import Image

import sketchpatch
from helpers import compose_cfg, run_main, write_paper_png
from sketchpatch.models.checkpoint import export_inference_checkpoint
from sketchpatch.train import train

SRC = str(Path(sketchpatch.__file__).resolve().parents[1])  # this checkout, for subprocesses
HYDRA_RUN = {".hydra", ".hydra/config.yaml", ".hydra/hydra.yaml", ".hydra/overrides.yaml"}


class Evil:
    """Unpickling this runs code: a checkpoint must never do that."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def write_png_header(path: Path, width: int, height: int) -> Path:
    """A PNG that declares ``width x height`` pixels (its data is a few bytes)."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
        return struct.pack(">I", len(data)) + kind + data + crc

    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(b"\0" * 64))
        + chunk(b"IEND", b"")
    )  # fmt: skip
    return path


@pytest.fixture(scope="module")
def ckpts(tmp_path_factory) -> dict[str, Path]:
    """A tiny ST checkpoint, and bad ones: corrupt, malicious, wrong kind, inference-only,
    weights with a NaN."""
    root = tmp_path_factory.mktemp("failures")
    cfg = compose_cfg(
        "train",
        ["style=double", "style.size=256", "experiment=smoke", "preview.enabled=false"]
        + ["trainer.max_epochs=1"],
        root / "run",
        root / "cache",
    )
    good = Path(train(cfg)["checkpoint"])
    (root / "corrupt.ckpt").write_bytes(b"\x80\x02garbage" * 10)
    (root / "evil.ckpt").write_bytes(pickle.dumps(Evil(root / "PWNED")))
    ckpt = torch.load(good, weights_only=True)
    ckpt["sketchpatch"]["kind"] = "cyclegan"
    torch.save(ckpt, root / "cyclegan.ckpt")
    export_inference_checkpoint(good, root / "inference.ckpt")
    ckpt["sketchpatch"]["kind"] = "st"
    next(v for k, v in ckpt["state_dict"].items() if k.startswith("generator."))[0] = np.nan
    torch.save(ckpt, root / "nan.ckpt")
    return {
        "ckpt": good,
        "corrupt": root / "corrupt.ckpt",
        "evil": root / "evil.ckpt",
        "cyclegan": root / "cyclegan.ckpt",
        "inference": root / "inference.ckpt",
        "nan": root / "nan.ckpt",
        "pwned": root / "PWNED",
    }


@pytest.fixture()
def work(tmp_path, paired_images, monkeypatch) -> Path:
    """A working folder (the cwd) with ``in/`` (two sketches), ``mixed/``, ``bomb/`` and
    ``pipe/`` (two sketches and a file that is no image, a PNG declaring 60000 x 60000 px, a
    named pipe), ``clash/`` (``a.png`` and ``a.jpg``), ``truth/`` (``a.png``,
    ``a_truth.png``), ``empty/``, ``notes.txt`` and ``keep/`` (an existing folder)."""
    _, plain = paired_images
    small = np.ascontiguousarray(plain[:, :100, :120])
    for name in ("in", "mixed", "bomb", "pipe", "clash", "truth", "empty", "keep"):
        (tmp_path / name).mkdir()
    for folder in ("in", "mixed", "bomb", "pipe"):
        write_paper_png(tmp_path / folder / "a.png", small)
        write_paper_png(tmp_path / folder / "b.png", small)
    (tmp_path / "mixed" / "bad.png").write_bytes(b"not an image")
    write_png_header(tmp_path / "bomb" / "huge.png", 60000, 60000)
    os.mkfifo(tmp_path / "pipe" / "p.png")
    for name in ("clash/a.png", "truth/a.png", "truth/a_truth.png"):
        write_paper_png(tmp_path / name, small)
    Image.fromarray(np.full((20, 20), 255, np.uint8)).save(tmp_path / "clash" / "a.jpg")
    (tmp_path / "notes.txt").write_text("no sketch")
    (tmp_path / "keep" / "old.txt").write_text("kept")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def snapshot(root: Path) -> set[str]:
    """Every path under ``root``, relative, folders included."""
    return {p.relative_to(root).as_posix() for p in root.rglob("*")}


@dataclass(frozen=True)
class Case:
    """One command line, what it must print and leave.

    Attributes:
        id: the case's name.
        command: ``stylize``, ``train``, ``train_baseline`` or ``evaluate``.
        args: arguments; ``{ckpt}``, ``{corrupt}``, ... name the checkpoints of the fixture.
        code: the exit code.
        message: a substring of the last ``error:`` line (None: no error line).
        new: paths the run leaves under the working folder (relative); anything else new,
            or anything gone, fails the case.
        errors: how many ``error:`` lines (each failed item, then the summary).
        first: a substring of the first ``error:`` line (the first failed item).
        failures: the inputs ``manifest.json`` lists as failed (stylize runs that wrote it).
        setup: a folder made before the run (relative).
    """

    id: str
    command: str
    args: tuple[str, ...]
    code: int
    message: str | None
    new: frozenset[str] = field(default_factory=frozenset)
    errors: int = 1
    first: str | None = None
    failures: tuple[str, ...] = ()
    setup: str | None = None


STYLE = ("progress=false", "precision=32")
OUT_OK = frozenset({"out", "out/a.png", "out/b.png", "out/manifest.json", "out/stylize.log"})
OUT_OK |= {f"out/{p}" for p in HYDRA_RUN}
OUT_NONE = frozenset({"out", "out/manifest.json", "out/stylize.log"} | {f"out/{p}" for p in
                      HYDRA_RUN})  # fmt: skip
TRAIN = ("experiment=smoke", "hydra.run.dir=runs/x", "paths.cache_dir=cache")

CASES = [
    # -- stylize: nothing could start (2), nothing written ---------------------------------
    Case("output_is_input", "stylize", ("ckpt={ckpt}", "input=in", "output=in"), 2,
         "output=in: is inside the input folder in"),
    Case("output_inside_input", "stylize", ("ckpt={ckpt}", "input=in", "output=in/sub"), 2,
         "is inside the input folder"),
    Case("output_overwrites_file_input", "stylize", ("ckpt={ckpt}", "input=in/a.png",
         "output=in"), 2, "would overwrite the input in/a.png"),
    Case("output_is_a_file", "stylize", ("ckpt={ckpt}", "input=in/a.png", "output=notes.txt"),
         2, "output=notes.txt: is a file, not a folder"),
    Case("output_inside_a_file", "stylize", ("ckpt={ckpt}", "input=in",
         "output=in/a.png/sub"), 2, "in/a.png is a file, so no folder can be made in it"),
    Case("missing_checkpoint", "stylize", ("ckpt=none.ckpt", "input=in", "output=out"), 2,
         "none.ckpt: checkpoint not found"),
    Case("no_checkpoint", "stylize", ("input=in", "output=out"), 2, "needs ckpt=PATH"),
    Case("corrupt_checkpoint", "stylize", ("ckpt={corrupt}", "input=in", "output=out"), 2,
         "not a readable checkpoint"),
    Case("malicious_checkpoint", "stylize", ("ckpt={evil}", "input=in", "output=out"), 2,
         "refused by the weights-only loader"),
    Case("wrong_kind_checkpoint", "stylize", ("ckpt={cyclegan}", "input=in", "output=out"), 2,
         "not an ST generator"),
    Case("existing_output_kept", "stylize", ("ckpt={corrupt}", "input=in", "output=keep"), 2,
         "not a readable checkpoint"),
    Case("missing_input", "stylize", ("ckpt={ckpt}", "input=nope", "output=out"), 2,
         "nope: no such file or folder"),
    Case("no_input", "stylize", ("ckpt={ckpt}", "output=out"), 2,
         "input=FILE_OR_DIR is required"),
    Case("empty_input_folder", "stylize", ("ckpt={ckpt}", "input=empty", "output=out"), 2,
         "empty: folder holds no image files"),
    Case("input_not_a_sketch", "stylize", ("ckpt={ckpt}", "input=notes.txt", "output=out"), 2,
         "unsupported file type .txt"),
    Case("bad_seam", "stylize", ("ckpt={ckpt}", "input=in", "seam=foo"), 2,
         "seam=foo: must be one of straight, mincut"),
    Case("bad_batch", "stylize", ("ckpt={ckpt}", "input=in", "batch=0"), 2,
         "batch=0: must be an integer >= 1"),
    Case("bad_precision", "stylize", ("ckpt={ckpt}", "input=in", "precision=fp8"), 2,
         "precision=fp8: must be one of auto, bf16, 32"),
    Case("bad_strip", "stylize", ("ckpt={ckpt}", "input=in", "grid.strip=abc"), 2,
         "grid.strip=abc: must be an integer >= 1 or null"),
    Case("bad_paste_keep", "stylize", ("ckpt={ckpt}", "input=in", "paste_keep=2"), 2,
         "paste_keep=2: must be a number in [0, 1]"),
    Case("bad_max_pixels", "stylize", ("ckpt={ckpt}", "input=in", "max_pixels=-5"), 2,
         "max_pixels=-5: must be an integer >= 1"),
    Case("bad_backend", "stylize", ("ckpt={ckpt}", "input=in", "backend=foo"), 2, "backend"),
    Case("unknown_key", "stylize", ("ckpt={ckpt}", "input=in", "no_such_key=1"), 2,
         "bad command line: Could not override 'no_such_key'"),
    Case("unknown_order", "stylize", ("ckpt={ckpt}", "input=in", "order=zigzag"), 2,
         "bad command line: In 'stylize': Could not find 'order/zigzag'"),
    Case("colliding_outputs", "stylize", ("ckpt={ckpt}", "input=clash", "output=out"), 2,
         "clash/a.jpg and clash/a.png would both write out/a.png"),
    Case("colliding_truth", "stylize", ("ckpt={ckpt}", "input=truth", "output=out",
         "truth=true"), 2, "truth/a.png and truth/a_truth.png would both write out/a_truth.png"),
    Case("output_cannot_be_made", "stylize", ("ckpt={ckpt}", "input=in", "output=/proc/x"), 2,
         "choose a folder you can write to"),
    Case("nonfinite_checkpoint", "stylize", ("ckpt={nan}", "input=in", "output=out"), 2,
         "weight tensors hold NaN or infinite values"),
    # -- stylize: some items failed (1), the others written --------------------------------
    Case("bad_file_in_folder", "stylize", ("ckpt={ckpt}", "input=mixed", "output=out", *STYLE),
         1, "1 sketch(es) failed, 2 written to out", OUT_OK, errors=2,
         first="mixed/bad.png: not an image file", failures=("mixed/bad.png",)),
    Case("decompression_bomb_in_folder", "stylize", ("ckpt={ckpt}", "input=bomb",
         "output=out", *STYLE), 1, "1 sketch(es) failed, 2 written to out", OUT_OK, errors=2,
         first="bomb/huge.png: image is 3600000000 pixels", failures=("bomb/huge.png",)),
    Case("named_pipe_in_folder", "stylize", ("ckpt={ckpt}", "input=pipe", "output=out",
         *STYLE), 1, "1 sketch(es) failed, 2 written to out", OUT_OK, errors=2,
         first="pipe/p.png: not a regular file (a named pipe)", failures=("pipe/p.png",)),
    Case("named_pipe_input", "stylize", ("ckpt={ckpt}", "input=pipe/p.png", "output=out",
         *STYLE), 1, "1 sketch(es) failed, 0 written to out", OUT_NONE, errors=2,
         first="pipe/p.png: not a regular file", failures=("pipe/p.png",)),
    Case("unwritable_output_file", "stylize", ("ckpt={ckpt}", "input=in", "output=out",
         *STYLE), 1, "1 sketch(es) failed, 1 written to out",
         OUT_OK, errors=2,
         first="in/a.png: cannot write out/a.png (Is a directory)", failures=("in/a.png",),
         setup="out/a.png"),
    Case("too_large", "stylize", ("ckpt={ckpt}", "input=in", "output=out", "max_pixels=100",
         *STYLE), 1, "2 sketch(es) failed, 0 written to out", OUT_NONE, errors=3,
         first="more than max_pixels=100; to allow it, raise the limit: max_pixels=12000",
         failures=("in/a.png", "in/b.png")),
    # -- stylize: everything done (0) ------------------------------------------------------
    Case("all_written", "stylize", ("ckpt={ckpt}", "input=in", "output=out", *STYLE), 0, None,
         OUT_OK, errors=0),
    # -- train / train_baseline: nothing could start (2), no run folder --------------------
    Case("train_negative_batch", "train", (*TRAIN, "data.batch_size=-1"), 2,
         "data.batch_size=-1: must be an integer >= 1"),
    Case("train_steps_not_a_number", "train", (*TRAIN, "trainer.max_steps=abc"), 2,
         "trainer.max_steps=abc: must be an integer >= -1"),
    Case("train_bad_precision", "train", (*TRAIN, "trainer.precision=fp8"), 2,
         "trainer.precision=fp8: must be one of auto, bf16-mixed"),
    Case("train_zero_lr", "train", (*TRAIN, "model.optim.lr=0"), 2, "model.optim.lr=0"),
    Case("train_bad_stride", "train", (*TRAIN, "data.mining.stride=0"), 2,
         "data.mining.stride=0: must be an integer >= 1"),
    Case("train_unknown_experiment", "train", ("experiment=nope",), 2,
         "Could not find 'experiment/nope'"),
    Case("resume_missing", "train", (*TRAIN, "ckpt_path=none.ckpt"), 2,
         "ckpt_path=none.ckpt: checkpoint not found"),
    Case("resume_corrupt", "train", (*TRAIN, "ckpt_path={corrupt}"), 2,
         "not a readable checkpoint"),
    Case("resume_malicious", "train", (*TRAIN, "ckpt_path={evil}"), 2,
         "refused by the weights-only loader"),
    Case("resume_wrong_kind", "train", (*TRAIN, "ckpt_path={cyclegan}"), 2,
         "a 'cyclegan' checkpoint, this run resumes a 'st' one"),
    Case("resume_inference_copy", "train", (*TRAIN, "ckpt_path={inference}"), 2,
         "holds no training state"),
    Case("resume_other_size", "train", (*TRAIN, "ckpt_path={ckpt}", "net.generator.ngf=4"), 2,
         "holds a network of another size than this run's (generator.model.1.weight is "
         "[8, 1, 7, 7] there, [4, 1, 7, 7] here; its generator: ngf=8 n_blocks=1"),
    Case("missing_exemplar", "train", (*TRAIN, "style=paired", "style.styled=missing.png",
         "style.plain=in/a.png"), 2, "missing.png: no such file or folder"),
    Case("sweep_bad_shared_value", "train", ("-m", "loss=recon,full", "trainer.max_steps=abc",
         "experiment=smoke", "hydra.sweep.dir=sweep"), 2, "trainer.max_steps=abc"),
    Case("sweep_bad_point", "train", ("-m", "data.batch_size=-1,8", "experiment=smoke",
         "hydra.sweep.dir=sweep", "paths.cache_dir=cache"), 2,
         "data.batch_size=-1: must be an integer >= 1"),
    Case("baseline_resume_corrupt", "train_baseline", (*TRAIN, "ckpt_path={corrupt}"), 2,
         "not a readable checkpoint"),
    # -- evaluate ------------------------------------------------------------------------
    Case("evaluate_no_run", "evaluate", (), 2, "run=RUN_DIR is required"),
    Case("evaluate_missing_run", "evaluate", ("run=nope",), 2, "nope"),
    Case("evaluate_bad_sigma", "evaluate", ("run=keep", "metrics.blur_sigma=-1"), 2,
         "metrics.blur_sigma=-1: must be a number >= 0"),
]  # fmt: skip


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_exit_code_message_and_leftovers(case, ckpts, work, monkeypatch, capsys):
    args = [a.format(**{k: str(v) for k, v in ckpts.items()}) for a in case.args]
    if case.setup:
        (work / case.setup).mkdir(parents=True)
    before = snapshot(work)
    code, errors, stderr = run_main(case.command, args, monkeypatch, capsys)
    assert code == case.code, stderr[-2000:]
    assert "Traceback" not in stderr
    assert len(errors) == case.errors, errors
    if case.message is not None:
        assert case.message in errors[-1], errors
    after = snapshot(work)
    assert before <= after, f"removed: {sorted(before - after)}"
    assert after - before == set(case.new) - before, sorted(after - before)
    assert not ckpts["pwned"].exists()
    if case.first is not None:
        assert case.first in errors[0], errors
    if case.command == "stylize" and (work / "out" / "manifest.json").exists():
        manifest = json.loads((work / "out" / "manifest.json").read_text())
        assert [f["input"] for f in manifest["failures"]] == list(case.failures)
        assert [f"error: {f['error']}" for f in manifest["failures"]] == errors[:-1]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output_folder(ckpts, work, monkeypatch, capsys):
    (work / "ro").mkdir()
    (work / "ro").chmod(0o555)
    try:
        code, errors, _ = run_main(
            "stylize", [f"ckpt={ckpts['ckpt']}", "input=in", "output=ro"], monkeypatch, capsys
        )
        assert code == 2 and "output=ro: folder is not writable" in errors[-1]
        assert not any((work / "ro").iterdir())
    finally:
        (work / "ro").chmod(0o755)


def test_gpu_on_a_cpu_only_torch(ckpts, work, monkeypatch, capsys):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    monkeypatch.setattr(torch.version, "cuda", None)
    before = snapshot(work)
    args = [f"ckpt={ckpts['ckpt']}", "input=in", "output=out", "device=gpu"]
    code, errors, stderr = run_main("stylize", args, monkeypatch, capsys)
    assert code == 2 and "Traceback" not in stderr
    assert errors == [
        f"error: device=gpu: this torch ({torch.__version__}) is built without GPU support; "
        "use device=auto or device=cpu"
    ]
    assert snapshot(work) == before
    with pytest.raises(ValueError, match="built without GPU support"):
        sketchpatch.Stylizer.from_checkpoint(ckpts["ckpt"], device="gpu", backend="eager")


# the shipped double model on ONNX Runtime; the writer waits after the first sketch, so the
# signal always comes mid-run
WAIT_AFTER_FIRST = """
import sys, time
from sketchpatch import stylize
from sketchpatch.inference.writer import StylizedWriter

write_batch = StylizedWriter.write_batch

def write_then_wait(self, *args):
    write_batch(self, *args)
    open("written.flag", "w").close()  # the batch is written and counted
    time.sleep(120)

StylizedWriter.write_batch = write_then_wait
stylize.main()
"""


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_writes_the_manifest_of_what_finished(work, sig, code):
    args = ["style=double", "backend=onnx", "input=in", "output=out", "progress=false"]
    env = {**os.environ, "PYTHONPATH": SRC, "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, "-c", WAIT_AFTER_FIRST, *args]
    proc = subprocess.Popen(
        cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 120
    # wait until the first batch is written and counted (a.png alone can exist a moment
    # before the writer has counted it)
    while not (work / "written.flag").exists() and proc.poll() is None:
        assert time.monotonic() < deadline, "no sketch written"
        time.sleep(0.05)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err[-2000:]
    assert "Traceback" not in err
    name = signal.Signals(sig).name
    assert [ln for ln in err.splitlines() if ln.startswith("error: ")] == [
        f"error: interrupted by {name}: 1 sketch(es) written to out, out/manifest.json lists them"
    ]
    assert out.splitlines() == ["out/a.png"]
    manifest = json.loads((work / "out" / "manifest.json").read_text())
    assert [i["stem"] for i in manifest["items"]] == ["a"] and manifest["interrupted"] == name
    assert not (work / "out" / "b.png").exists()


@pytest.mark.slow
def test_shell_exit_code_and_one_line(ckpts, work):
    proc = subprocess.run(
        [sys.executable, "-m", "sketchpatch.stylize", f"ckpt={ckpts['ckpt']}", "input=in",
         "output=in"],
        capture_output=True, text=True, timeout=120, env={**os.environ, "PYTHONPATH": SRC},
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "error: output=in: is inside the input folder in; choose a folder outside it"
    ]
    assert sorted(p.name for p in (work / "in").iterdir()) == ["a.png", "b.png"]
