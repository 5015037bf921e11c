"""What made a figure: read or write the stamp of PNGs (``experiments.common.stamp_png``).

    .venv/bin/python -m experiments.stamp show PNG ...
    .venv/bin/python -m experiments.stamp write PNG ... --command CMD [--commit COMMIT]

``show`` prints one JSON line per file: its path and its ``sketchpatch:commit`` and
``sketchpatch:command`` (neither for a file without a stamp); ``write`` stamps each file in
place (commit: HEAD's unless given), its pixels unchanged, then shows it.
"""

from __future__ import annotations

import argparse
import json
import sys

from experiments.common import read_stamp, stamp_png


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="action", required=True)
    show = sub.add_parser("show", help="print the stamps")
    show.add_argument("png", nargs="+")
    write = sub.add_parser("write", help="stamp the files in place")
    write.add_argument("png", nargs="+")
    write.add_argument("--command", required=True, help="the command that made them")
    write.add_argument("--commit", default=None, help="default: HEAD, marked if dirty")
    args = parser.parse_args(argv)
    for path in args.png:
        if args.action == "write":
            stamp_png(path, args.command, args.commit)
        print(json.dumps({"path": path, **read_stamp(path)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
