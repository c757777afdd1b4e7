"""``quatcurve interpolate``: a C2 (or ``--order``) curve through every keyframe of trajectory files."""

from __future__ import annotations

import argparse
import re
from typing import Any

from .. import BSpline, io
from ..motion import PositionCurve
from . import CliError
from ._args import integer
from ._trajectory import Result, add_input_options, add_output_options, add_sampling_options, end_condition, run_files

__all__ = ["register", "run", "build", "locate_row"]

DESCRIPTION = """\
Read keyframes from FILE (TUM, EuRoC ground truth, CSV or JSON: see quatcurve.io), build the
B-spline of --order (default 4: cubic, C2) through every keyframe rotation (and, when the file
has positions, the interpolating B-spline of the positions on the same knots), and write its
samples: by default at the file's own stamps, or --samples N, --dt DT, --at TIMES.

Absolute time stamps (Unix epoch seconds, EuRoC nanoseconds) stay exact: the curve is built on
the seconds since the first stamp and the output carries absolute stamps again.

Output (--out-format, default from --out's suffix, else csv):
  csv    t,qx,qy,qz,qw[,x,y,z],wx,wy,wz,ax,ay,az[,vx,vy,vz][,tx,ty,tz]: quaternion scalar-last,
         body angular velocity (rad/s) and acceleration (rad/s^2) (--rate-frame world for the
         world frame), linear velocity, torque with --inertia
  tum    timestamp tx ty tz qx qy qz qw          euroc  the EuRoC ground-truth columns
  glb    a glTF 2.0 animation (--out FILE.glb)
Errors: one line FILE:LINE:COL: message on stderr, exit status 2 (bad input), 1 (internal).
"""

EXAMPLES = """\
examples:
  quatcurve interpolate groundtruth.txt --samples 2000 --out smooth.csv
  quatcurve interpolate keys.csv --start clamped:0,0,0 --end clamped:0,0,0 --inertia 1,2,3
  quatcurve interpolate loop.csv --start periodic --end periodic --out loop.glb
  quatcurve interpolate a.txt b.txt c.txt --out-dir out/ --jobs 2
"""


def register(subparsers: Any) -> None:
    """Adds the ``interpolate`` subcommand.

    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> p.parse_args(["interpolate", "k.csv", "--dt", "0.5"]).sample_dt
    0.5
    """
    p = subparsers.add_parser("interpolate", help="a smooth curve through every keyframe of trajectory files",
                              description=DESCRIPTION, epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p)
    p.add_argument("--order", type=integer(3, 6), default=4, help="B-spline order 3..6 (default: 4, cubic, C2)")
    p.add_argument("--start", default="natural", metavar="END",
                   help="start condition: natural (default), periodic, or clamped:wx,wy,wz (body rad/s)")
    p.add_argument("--end", default="natural", metavar="END", help="end condition (as --start)")
    add_sampling_options(p, "--dt")
    add_output_options(p)
    p.set_defaults(func=run)


_ROW = re.compile(r"\b(times|rotations|positions|points)\[(\d+)\]")


def locate_row(traj: io.Trajectory, message: str) -> str:
    """``FILE:LINE:1: message`` for a library error naming a keyframe row (``times[i]``,
    ``rotations[i]``, ...), else ``FILE: message``."""
    m = _ROW.search(message)
    where = traj.line_of(int(m.group(2))) if m else None
    if where is not None:
        return f"{where[0]}:{where[1]}:1: {message}"
    src = traj.line_of(0)
    return f"{src[0] if src else '<input>'}: {message}"


def build(traj: io.Trajectory, args: argparse.Namespace) -> Result:
    """The interpolating curves of one trajectory."""
    start, end = end_condition(args.start, "--start"), end_condition(args.end, "--end")
    if len(traj) < 2:
        raise CliError(locate_row(traj, f"need at least 2 keyframes, got {len(traj)}"))
    try:
        curve, (iterations, error) = BSpline.interpolate(traj.times, traj.rotations, order=args.order, start=start,
                                                         end=end, return_info=True)
        position = None
        if traj.positions is not None:
            if start == "periodic" or end == "periodic":
                position = PositionCurve.interpolate(traj.times, traj.positions, args.order, ends="periodic")
            else:
                position = PositionCurve.interpolate(traj.times, traj.positions, args.order, ends="natural")
    except ValueError as e:
        raise CliError(locate_row(traj, str(e))) from None
    return Result(curve, position, f"{len(traj)} keyframes, order {args.order}, keyframe error {error:.2g} rad")


def run(args: argparse.Namespace) -> int:
    """Runs ``quatcurve interpolate`` for parsed ``args``."""
    end_condition(args.start, "--start")
    end_condition(args.end, "--end")
    return run_files(args, build, "quatcurve interpolate")
