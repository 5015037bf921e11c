"""``python -m sketchpatch.web [--port 7860] [--host 127.0.0.1] [--ckpt PATH ...]``.

Serves the demo page on this machine until Ctrl-C; nothing is fetched from the network.
It answers requests addressed to the bound host and port only; a client other than the page
sends ``Origin: http://HOST:PORT`` with its POSTs.
"""

from __future__ import annotations

import argparse
import logging
import os
from pathlib import Path

from sketchpatch.web.app import DEFAULT_PORT, Demo, make_server


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments and serve until interrupted."""
    parser = argparse.ArgumentParser(prog="python -m sketchpatch.web", description=__doc__)
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on")
    parser.add_argument("--port", type=int, default=int(os.environ.get("PORT", DEFAULT_PORT)))
    parser.add_argument(
        "--ckpt",
        action="append",
        default=[],
        metavar="PATH",
        help="an ST checkpoint to offer by name (repeatable), beside the shipped styles",
    )
    parser.add_argument(
        "--no-paths", action="store_true", help="hide the checkpoint path box of the page"
    )
    parser.add_argument("--device", default="cpu", help="torch device (cpu, cuda)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    checkpoints = {}
    for p in args.ckpt:
        path = Path(p).expanduser()
        if not path.is_file():
            parser.error(f"--ckpt {p}: no such file")
        checkpoints[path.stem if path.stem not in checkpoints else str(path)] = path
    demo = Demo(checkpoints=checkpoints, allow_paths=not args.no_paths, device=args.device)
    server = make_server(demo, args.host, args.port)
    host = f"[{args.host}]" if ":" in args.host else args.host
    print(f"sketchpatch demo on http://{host}:{server.server_port}/ (Ctrl-C stops it)")
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


if __name__ == "__main__":
    main()
