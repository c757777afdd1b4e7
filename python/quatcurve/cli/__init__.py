"""The ``quatcurve`` command line.

Subcommands are modules of this package: every module ``quatcurve.cli.<name>`` that defines
``register(subparsers)`` is picked up automatically (in name order). ``register`` adds its
parser with ``subparsers.add_parser(...)`` and sets ``func=<callable(args) -> int>`` with
``set_defaults``. To add ``quatcurve paper`` create ``quatcurve/cli/paper.py``; nothing else
needs editing. Errors a user can cause should be raised as :class:`CliError` (one line on
stderr, exit status 2).

:func:`main` is the boundary: whatever happens below it ends as one line on stderr and an exit
status: 0 ok; 2 bad input (usage, unreadable or damaged files, invalid values: argparse errors
and :class:`CliError`); 1 an internal error (any other exception: its type and message and a
request to report it; ``MemoryError`` says out of memory); 130 interrupted (Ctrl-C). A closed
standard output (``quatcurve eval ... | head -1``) ends quietly with status 1, as the SIGPIPE
note of Python's ``signal`` documentation does. ``quatcurve --debug ...`` also prints the
traceback.

>>> main(["--version"])  # doctest: +SKIP
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import traceback
import warnings
from typing import List, NoReturn, Optional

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


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line: ``PROG: error: MESSAGE (see 'PROG --help')``."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    """The full parser with every registered subcommand.

    >>> p = build_parser()
    >>> p.parse_args(["eval", "keys.csv"]).curve
    'bspline'
    """
    parser = _Parser(
        prog="quatcurve",
        description=(
            "Unit-quaternion curves in the cumulative form of Kim, Kim & Shin (SIGGRAPH 1995): "
            "build a curve from keyframes or control rotations, sample orientation and exact "
            "physical angular velocity/acceleration, plot it on the unit sphere."
        ),
        epilog="Run 'quatcurve SUBCOMMAND --help' for the options of each subcommand.",
    )
    parser.add_argument("--version", action="version", version=f"quatcurve {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="on an error also print the Python traceback (for bug reports)")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", title="subcommands")
    sub.required = True
    for name in _subcommand_modules():
        mod = importlib.import_module(name)
        if hasattr(mod, "register"):
            mod.register(sub)
    for p in sub.choices.values():  # --debug also after the subcommand; SUPPRESS keeps the global value
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    return parser


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the flush at exit does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # stdout without a file descriptor (tests)
        pass


def main(argv: Optional[List[str]] = None) -> int:
    """Runs the command line; returns the exit status (0 ok, 2 bad input, 1 internal error,
    130 interrupted); never raises.

    >>> main(["eval", "/nonexistent.csv"])
    2
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # --help, --version (0) and usage errors (2, one line already printed)
        return e.code if isinstance(e.code, int) else 2
    prog = f"quatcurve {args.command}"
    debug = getattr(args, "debug", False)
    error: Optional[BaseException] = None
    try:
        with warnings.catch_warnings():
            if not debug:  # numpy's RuntimeWarnings etc. would add lines; the outcome is checked anyway
                warnings.simplefilter("ignore")
            status = int(args.func(args) or 0)
        try:
            sys.stdout.flush()  # a closed pipe shows here, inside the try
        except BrokenPipeError:
            raise
        except OSError as e:  # a full disk
            raise CliError(f"{prog}: standard output: cannot write: {e.strerror or e}") from None
        return status
    except BrokenPipeError:
        _quiet_stdout()
        return 1
    except KeyboardInterrupt as e:
        error, message, status = e, "interrupted", 130
    except CliError as e:
        error, message, status = e, str(e) or "error", 2
    except MemoryError as e:
        error, message, status = e, f"{prog}: out of memory{': ' + str(e) if str(e) else ''}", 1
    except Exception as e:  # the boundary: nothing escapes as a traceback
        error, status = e, 1
        message = (f"{prog}: internal error ({type(e).__name__}: {e}); this is a bug in quatcurve, "
                   f"please report it with the command line and the output of 'quatcurve --debug ...'")
    if debug:
        traceback.print_exception(type(error), error, error.__traceback__)
    lines = message.splitlines()
    print(lines[0] if lines else "error", file=sys.stderr)
    return status
