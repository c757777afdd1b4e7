"""The ``quatcurve`` command line.

Subcommands are modules of this package: every module ``quatcurve.cli.<name>`` that defines
``register(subparsers)`` is picked up automatically (in name order). ``register`` adds its
parser with ``subparsers.add_parser(...)`` and sets ``func=<callable(args) -> int>`` with
``set_defaults``. To add ``quatcurve paper`` create ``quatcurve/cli/paper.py``; nothing else
needs editing. Errors a user can cause should be raised as :class:`CliError` (one line on
stderr, exit status 2).

>>> main(["--version"])  # doctest: +SKIP
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from typing import List, Optional

from .. import __version__

__all__ = ["CliError", "build_parser", "main"]


class CliError(Exception):
    """A user error: printed as one line on stderr, exit status 2.

    >>> str(CliError("keys.csv:3:7: not a number: 'x'"))
    "keys.csv:3:7: not a number: 'x'"
    """


def _subcommand_modules() -> List[str]:
    return sorted(
        f"{__name__}.{m.name}"
        for m in pkgutil.iter_modules(__path__)
        if not m.name.startswith("_")
    )


def build_parser() -> argparse.ArgumentParser:
    """The full parser with every registered subcommand.

    >>> p = build_parser()
    >>> p.parse_args(["eval", "keys.csv"]).curve
    'bspline'
    """
    parser = argparse.ArgumentParser(
        prog="quatcurve",
        description=(
            "Unit-quaternion curves in the cumulative form of Kim, Kim & Shin (SIGGRAPH 1995): "
            "build a curve from keyframes or control rotations, sample orientation and exact "
            "physical angular velocity/acceleration, plot it on the unit sphere."
        ),
        epilog="Run 'quatcurve SUBCOMMAND --help' for the options of each subcommand.",
    )
    parser.add_argument("--version", action="version", version=f"quatcurve {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", title="subcommands")
    sub.required = True
    for name in _subcommand_modules():
        mod = importlib.import_module(name)
        if hasattr(mod, "register"):
            mod.register(sub)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """Runs the command line; returns the exit status (0 ok, 2 usage or input error).

    >>> main(["eval", "/nonexistent.csv"])
    2
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CliError as e:
        print(str(e).splitlines()[0] if str(e) else "error", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
