"""``quatcurve view``: a self-contained HTML page that plays a ``.glb`` with three.js, opened in
the browser."""

from __future__ import annotations

import argparse
import sys
import webbrowser
from pathlib import Path
from typing import Any

from . import CliError
from ._output import atomic_output, check_folder

__all__ = ["register", "run"]

DESCRIPTION = """\
Write a self-contained HTML page that plays FILE.glb (a glTF 2.0 binary, e.g. from
`quatcurve animate --out FILE.glb`) with three.js, and open it in the web browser.

The page holds the .glb (base64) and the three.js viewer: it fetches nothing and works from
file://, so it can be mailed or archived as it is. It plays the first animation in a loop
(play/pause, time slider, drag to orbit, wheel to zoom). PAGE.html?t=1.5 shows time 1.5 s still;
?clip=N shows animation N.

Errors: one line on stderr, exit status 2 for bad input (FILE: message), 1 for an internal
error. The page is written whole or not at all.
"""

EXAMPLES = """\
examples:
  quatcurve view motion.glb
  quatcurve view motion.glb --out motion.html --no-open
"""


def register(subparsers: Any) -> None:
    """Adds the ``view`` subcommand."""
    p = subparsers.add_parser(
        "view",
        help="self-contained HTML page playing a .glb with three.js, opened in the browser",
        description=DESCRIPTION,
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE.glb", help="the glTF binary to play")
    p.add_argument("--out", metavar="PAGE.html", help="the page to write (default: FILE.html beside FILE.glb)")
    p.add_argument("--no-open", action="store_true", help="write the page only, do not open a browser")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Runs ``quatcurve view``."""
    from ..viewer import write_viewer

    out = args.out if args.out is not None else str(Path(args.file).with_suffix(".html"))
    if Path(out).suffix.lower() not in (".html", ".htm"):
        raise CliError(f"quatcurve view: --out must end in .html, got {out!r}")
    check_folder(out, "--out")
    with atomic_output(out) as tmp:
        try:
            write_viewer(args.file, tmp)
        except ValueError as e:
            raise CliError(str(e)) from None
    print(f"quatcurve view: wrote {out}", file=sys.stderr)
    if not args.no_open:
        url = Path(out).resolve().as_uri()
        if not webbrowser.open(url):
            print(f"quatcurve view: no web browser found; open {url}", file=sys.stderr)
    return 0
