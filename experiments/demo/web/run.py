"""The web demo in a headless Chromium: the screenshot in docs/web.md, ``screenshot.png`` beside
this script, and ``run.json`` (what the page showed, the commit, the machine).

Starts the demo on a free local port, uploads a built-in sample sketch, stylizes it with
the given checkpoint and saves the page.

Usage::

    .venv/bin/python -m experiments.demo.web.run --ckpt PATH [--sample house] [--order bfs]

The screenshot is stamped with the commit and the command (``make figures`` runs it with the
shipped ``double`` model).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import threading
import time
from pathlib import Path

from experiments.common import command_line, git_commit, machine_facts, stamp_png

from sketchpatch.data import io
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.web.app import Demo, make_server
from sketchpatch.web.headless import stylize_in_browser

HERE = Path(__file__).resolve().parent
MODULE = "experiments.demo.web.run"


def main(argv: list[str] | None = None) -> None:
    """Parse ``argv``, run the page once, write the stamped screenshot and ``run.json``."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--ckpt", required=True, type=Path, help="an ST checkpoint")
    parser.add_argument("--sample", default="house", choices=sorted(sample_sketches()))
    parser.add_argument("--order", default="bfs")
    parser.add_argument("--out", type=Path, default=HERE / "screenshot.png")
    args = parser.parse_args(argv)
    commit, machine = git_commit(), machine_facts()  # before the screenshot changes the tree
    name = args.ckpt.stem
    server = make_server(Demo(checkpoints={name: args.ckpt}), port=0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    start = time.perf_counter()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            sketch = Path(tmp) / f"{args.sample}.png"
            io.write_ink(sketch, sample_sketches()[args.sample])
            seen = stylize_in_browser(
                f"http://127.0.0.1:{server.server_port}/",
                sketch,
                args.out,
                model=f"ckpt:{name}",
                order=args.order,
                settle=2.0,
            )
    finally:
        server.shutdown()
        server.server_close()
    record = {
        "command": "python -m experiments.demo.web.run "
        f"--ckpt {args.ckpt} --sample {args.sample} --order {args.order}",
        "seen": seen,
        "seconds": round(time.perf_counter() - start, 1),
        "commit": commit,
        "machine": machine,
    }
    stamp_png(args.out, command_line(MODULE, argv))
    (args.out.parent / "run.json").write_text(json.dumps(record, indent=2) + "\n")
    print(args.out)


if __name__ == "__main__":
    main()
