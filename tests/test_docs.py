"""The README and the manual in ``docs/``: every relative link and image resolves, the front
page stays a front page, and its quickstart commands run as written (at tiny size)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
import torch
from PIL import Image

from helpers import write_paper_png
from test_failures import run_main

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
MAX_README_CHARS = 12_500

FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", re.M | re.S)
INLINE_CODE = re.compile(r"`[^`\n]*`")
# [text](target) and ![alt](target), with an optional "title"
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HTML_SRC = re.compile(r"<(?:img|a)\s[^>]*?(?:src|href)=\"([^\"]+)\"", re.I)


def code_blocks(text: str) -> list[str]:
    """The bodies of the fenced code blocks of a Markdown text, in order."""
    return FENCE.findall(text)


def link_targets(text: str) -> list[str]:
    """Every link and image target outside code (fenced blocks and inline spans)."""
    prose = INLINE_CODE.sub("", FENCE.sub("", text))
    return LINK.findall(prose) + HTML_SRC.findall(prose)


def broken_links(page: Path) -> list[str]:
    """The relative targets of ``page`` that name no existing file or folder."""
    broken = []
    for target in link_targets(page.read_text()):
        if re.match(r"^(https?:|mailto:|#)", target):
            continue
        path = target.split("#", 1)[0]
        if not (page.parent / path).exists():
            broken.append(target)
    return broken


def readme_command(module: str, marker: str) -> list[str]:
    """The arguments of the README's ``python -m <module> ...`` line that holds ``marker``."""
    for block in code_blocks(README.read_text()):
        for line in block.splitlines():
            try:
                words = shlex.split(line, comments=True)
            except ValueError:  # an unbalanced quote: no command line
                continue
            if words[:3] == ["python", "-m", module] and marker in words:
                return words[3:]
    raise AssertionError(f"README.md has no `python -m {module} ... {marker}` line")


def test_link_checker_finds_what_it_should(tmp_path):
    page = tmp_path / "page.md"
    (tmp_path / "there.md").write_text("# There\n")
    page.write_text(
        "[ok](there.md#there) ![gone](figs/gone.png) [anchor](#top) [web](https://x.org/a.md)\n"
        "`[in code](nowhere.md)` [`code text`](missing/)\n```\n[block](nowhere.md)\n```\n"
    )
    assert broken_links(page) == ["figs/gone.png", "missing/"]


def test_docs_pages_exist():
    names = {page.name for page in PAGES}
    assert {"errors.md", "stylizing.md", "training.md", "architecture.md"} <= names
    assert "Exit codes and errors" in (ROOT / "docs" / "errors.md").read_text()


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_relative_links_and_images_resolve(page):
    assert broken_links(page) == []


def test_readme_is_a_front_page():
    text = README.read_text()
    assert len(text) <= MAX_README_CHARS, f"README.md has {len(text)} characters"
    first = code_blocks(text)[0]
    assert "make demo" in first and "make test" in first  # CI runs the README's `make test`
    for page in PAGES[1:]:  # every page of the manual is linked from the front page
        assert f"docs/{page.name}" in text, page.name


@pytest.mark.slow
def test_readme_quickstart_train_writes_a_checkpoint(tmp_path, monkeypatch, capsys):
    args = readme_command("sketchpatch.train", "experiment=smoke")
    tiny = ["style.size=256", "preview.enabled=false", "trainer.max_epochs=1"]
    run = [f"hydra.run.dir={tmp_path / 'run'}", f"paths.cache_dir={tmp_path / 'cache'}"]
    code, errors, err = run_main("train", [*args, *tiny, *run], monkeypatch, capsys)
    assert code == 0 and not errors, err[-2000:]
    ckpt = torch.load(tmp_path / "run" / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["sketchpatch"]["kind"] == "st" and ckpt["global_step"] > 0


@pytest.mark.slow
def test_readme_stylize_with_a_shipped_model(tmp_path, paired_images, monkeypatch, capsys):
    args = readme_command("sketchpatch.stylize", "style=double")
    folder, out = tmp_path / "in", tmp_path / "out"
    folder.mkdir()
    write_paper_png(folder / "a.png", paired_images[1][:, :100, :120].copy())
    placeholders = {"input=FILE_OR_DIR": f"input={folder}", "output=DIR": f"output={out}"}
    assert set(placeholders) <= set(args)
    args = [placeholders.get(arg, arg) for arg in args]
    code, errors, err = run_main("stylize", [*args, "progress=false"], monkeypatch, capsys)
    assert code == 0 and not errors, err[-2000:]
    assert Image.open(out / "a.png").size == Image.open(folder / "a.png").size
    assert (out / "manifest.json").is_file()
