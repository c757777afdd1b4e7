"""``quatcurve paper --out DIR``: the report reproducing the paper (figures, torque, continuity)."""

from __future__ import annotations

import argparse
import os
import time

from . import CliError
from ._args import MAX_TRIALS, integer


def register(sub: "argparse._SubParsersAction") -> None:
    """Adds the ``paper`` subcommand."""
    p = sub.add_parser(
        "paper",
        help="write an HTML report reproducing the paper's figures and claims",
        description=(
            "Writes DIR/index.html with PNG figures and CSV tables: Figures 2-6 from the library's own "
            "basis and curve code, the torque experiment of section 6.1 (our curves against Shoemake's, "
            "squad, Schlag's and scipy's RotationSpline), a continuity table and a multi-revolution "
            "Hermite example. Deterministic (fixed seeds)."
        ),
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--trials", type=integer(1, MAX_TRIALS), default=None, metavar="N",
                   help=f"random trials per step size in the torque experiment, 1..{MAX_TRIALS} "
                        "(default 40; 5 with --quick)")
    p.add_argument("--quick", action="store_true", help="small fast setting (two step sizes, few trials)")
    p.add_argument("--seed", type=integer(0, 2**63 - 1), default=1995, help="base random seed, >= 0 (default 1995)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Builds the report into ``args.out``; exit status 1 if any section failed."""
    from ..report import build

    trials = args.trials if args.trials is not None else (5 if args.quick else 40)
    if trials < 1:
        raise CliError(f"--trials must be at least 1, got {trials}")
    start = time.perf_counter()
    try:
        res = build(args.out, trials=trials, quick=args.quick, seed=args.seed)
    except OSError as e:
        raise CliError(f"{args.out}: {e.strerror or e}") from None
    print(f"report written to {os.path.abspath(res['index'])} in {time.perf_counter() - start:.1f} s")
    if res["failures"]:
        print("sections that failed: " + "; ".join(res["failures"]))
        return 1
    return 0
