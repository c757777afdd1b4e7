"""``quatcurve eval``: build a curve from a keyframe file, sample it, write CSV and a plot."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from typing import Any, List, Optional

import numpy as np

from .. import BSpline, Bezier, Curve, Hermite, PiecewiseSlerp
from ..keyframes import Keyframes, KeyframeError, read_keyframes
from . import CliError
from ._args import MAX_SAMPLES, integer, number_list, positive_float
from ._locate import locate
from ._output import atomic_output, check_finite, check_folder

__all__ = ["register", "build_curve", "sample_times", "run"]

CURVES = ("bspline", "bezier", "hermite", "slerp")
#: ``--curve bspline`` without ``--knots``: steps within this fraction of the mean step count as uniform
#: (200 Hz stamps with 0.3 µs of jitter are uniform; a dropped sample is not).
UNIFORM_TOLERANCE = 1e-3

DESCRIPTION = """\
Read timed rotations from FILE (CSV or JSON), build a quaternion curve, sample it and write
t, quaternion, angular velocity and angular acceleration as CSV.

The rows are CONTROL POINTS here (the default B-spline does not pass through them); for a curve
through every keyframe use 'quatcurve interpolate', for noisy samples 'quatcurve fit'.

Input columns (CSV header or JSON keys, any order):
  t               time
  qx,qy,qz,qw     quaternion, scalar-last (normalised on reading), or
  rx,ry,rz        rotation vector (rad)
  wx,wy,wz        optional body angular velocity (rad/s): Hermite end rates
JSON: a list of objects [{"t": 0, "qx": 0, ...}, ...] or {"keyframes": [...]}.

How the rows are used by --curve:
  bspline  control rotations of a B-spline of --order (default 4, cubic). Without --knots the
           times must be uniformly spaced (every step within 0.1% of the mean step): control i
           sits at t[0] + i*dt, phantom ends make the curve start at the first and end at the
           last rotation. With --knots (len(rows)+order
           values) the t column is not used.
  bezier   control rotations of one Bezier curve of degree len(rows)-1 over [t[0], t[-1]].
  hermite  exactly two rows: end rotations, end rates wx,wy,wz (default 0), --revolutions.
  slerp    keyframes, piecewise slerp through every row (times strictly increasing).

Output CSV columns: t,qx,qy,qz,qw,wx,wy,wz,ax,ay,az (quaternion scalar-last; angular velocity
rad/s and acceleration rad/s^2, body frame unless --rate-frame world). Without --out the CSV
goes to standard output. A malformed file gives one line FILE:LINE:COL: message on stderr and
exit status 2 (as does any invalid option); an internal error exit status 1. Numbers are plain
decimals (no 1_5, nan, inf). At most 1000000 samples (--samples, or what --dt gives). Output
files are written whole or not at all.
"""

EXAMPLES = """\
examples:
  quatcurve eval examples/keyframes.csv --samples 200 --out out.csv --plot out.png
  quatcurve eval examples/keyframes.json --curve slerp --dt 0.01 --rate-frame world
  quatcurve eval keys.csv --curve bspline --order 3 --knots 0,0,0,1,2,3,3,3
"""


def register(subparsers: Any) -> None:
    """Adds the ``eval`` subcommand.

    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> p.parse_args(["eval", "k.csv", "--curve", "slerp", "--dt", "0.1"]).dt
    0.1
    """
    p = subparsers.add_parser(
        "eval",
        help="sample a curve built from a keyframe file (CSV/JSON) into CSV and a plot",
        description=DESCRIPTION,
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="keyframe file, .csv or .json")
    p.add_argument("--curve", choices=CURVES, default="bspline", help="curve kind (default: bspline)")
    p.add_argument("--order", type=integer(), default=4, help="B-spline order k = degree + 1, 2..16 (default: 4)")
    p.add_argument("--knots", metavar="K0,K1,...", type=number_list,
                   help="B-spline knots, comma-separated, len(rows) + order non-decreasing values")
    p.add_argument("--form", choices=("local", "global"), default="local",
                   help="construction form: local (q0·Πexp, default) or global (Πexp·q0)")
    p.add_argument("--frame", dest="old_frame", metavar="FORM", help=argparse.SUPPRESS)  # refused in run()
    p.add_argument("--revolutions", type=integer(), default=0, help="Hermite: extra whole turns (default: 0)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--samples", type=integer(1, MAX_SAMPLES), metavar="N",
                   help=f"N evenly spaced samples over the domain, 1..{MAX_SAMPLES} (default: 200)")
    g.add_argument("--dt", type=positive_float(),
                   help=f"sample every DT > 0 time units from the start (end included; at most {MAX_SAMPLES} samples)")
    p.add_argument("--rate-frame", choices=("body", "world"), default="body",
                   help="frame of the written angular velocity/acceleration (default: body)")
    p.add_argument("--out", metavar="OUT.csv", help="write the samples here (default: standard output)")
    p.add_argument("--plot", metavar="OUT.png",
                   help="draw R(q(t))·axis on the unit sphere with |Ω| and |Ω̇| below (matplotlib; "
                        "the suffix picks the format: .png, .pdf, .svg, ...)")
    p.add_argument("--axis", choices=("x", "y", "z"), default="x", help="body axis drawn by --plot (default: x)")
    p.set_defaults(func=run)


def _curve_error(kf: Keyframes, e: ValueError) -> CliError:
    """A library ValueError → an error about an option, or about the file position it names."""
    msg = str(e)
    for option in ("knots", "order", "revolutions"):
        if msg.startswith(option):  # about an option, not the file
            return CliError(f"quatcurve eval: --{option}: {msg}")
    return CliError(str(locate(kf, msg)))


def build_curve(kf: Keyframes, args: argparse.Namespace) -> Curve:
    """The curve ``args.curve`` from the rows of ``kf`` (errors carry the file position).

    >>> from quatcurve.keyframes import parse_keyframes
    >>> kf = parse_keyframes("t,rx,ry,rz\\n0,0,0,0\\n1,0,0,1\\n2,0,1,1\\n", "k.csv")
    >>> ns = argparse.Namespace(curve="slerp", form="local", order=4, knots=None, revolutions=0)
    >>> build_curve(kf, ns).domain
    (0.0, 2.0)
    """
    q, t = kf.quats, kf.t
    if len(t) < 2:
        raise CliError(str(kf.error(len(t) - 1, "t", f"need at least 2 rows, got {len(t)}")))
    try:
        if args.curve == "bspline":
            if args.knots is not None:
                return BSpline(q, order=args.order, knots=np.array(args.knots, dtype=float), form=args.form)
            steps = np.diff(t)
            bad = np.nonzero(~(steps > 0))[0]
            if bad.size:
                raise kf.error(int(bad[0]) + 1, "t", "times must be strictly increasing for a uniform B-spline")
            bad = np.nonzero(np.abs(steps - steps[0]) > UNIFORM_TOLERANCE * steps[0])[0]
            if bad.size:
                i = int(bad[0])
                raise kf.error(i + 1, "t", f"times are not uniformly spaced: step {steps[i]:g} after steps of {steps[0]:g} "
                               f"(tolerance {UNIFORM_TOLERANCE:g} of the step); the rows are control points of a uniform "
                               "B-spline here: pass --knots, or use 'quatcurve interpolate' for a curve through keyframes")
            dt = (t[-1] - t[0]) / (len(t) - 1)  # the mean step: jitter far below it is not a change of spacing
            return BSpline(q, order=args.order, t0=float(t[0]), dt=float(dt), form=args.form)
        if args.curve == "bezier":
            return Bezier(q, times=(t[0], t[-1]), form=args.form)
        if args.curve == "hermite":
            if len(t) != 2:
                raise kf.error(min(len(t) - 1, 2), "t", f"hermite needs exactly 2 rows, got {len(t)}")
            w = kf.omega if kf.omega is not None else np.zeros((2, 3))
            return Hermite(q[0], q[1], w[0], w[1], times=(t[0], t[1]),
                           revolutions=args.revolutions, form=args.form)
        return PiecewiseSlerp(t, q, form=args.form)
    except KeyframeError as e:
        raise CliError(str(e)) from None
    except ValueError as e:
        raise _curve_error(kf, e) from None


def sample_times(domain: tuple, samples: Optional[int], dt: Optional[float]) -> np.ndarray:
    """``samples`` evenly spaced times over ``domain``, or every ``dt`` from the start (end
    included); at most ``MAX_SAMPLES`` either way.

    >>> sample_times((0.0, 1.0), None, 0.4)
    array([0. , 0.4, 0.8, 1. ])
    """
    a, b = domain
    if dt is not None:
        if not (np.isfinite(dt) and dt > 0):
            raise CliError(f"quatcurve eval: --dt must be positive, got {dt}")
        with np.errstate(all="ignore"):
            steps = (b - a) / dt
        if not steps < MAX_SAMPLES:  # also inf and NaN
            raise CliError(f"quatcurve eval: --dt {dt:g} gives more than {MAX_SAMPLES} samples over "
                           f"[{a:g}, {b:g}]; pass a larger --dt")
        n = int(np.floor(steps + 1e-9)) + 1
        t = a + dt * np.arange(n)
        return t if np.isclose(t[-1], b) else np.append(t, b)
    n = 200 if samples is None else samples
    if not 1 <= n <= MAX_SAMPLES:
        raise CliError(f"quatcurve eval: --samples must be 1..{MAX_SAMPLES}, got {n}")
    return np.linspace(a, b, n)


HEADER = "t,qx,qy,qz,qw,wx,wy,wz,ax,ay,az"


def write_csv(path: Optional[str], t: np.ndarray, q: np.ndarray, w: np.ndarray, a: np.ndarray) -> None:
    """Writes the sample table (header t,qx,qy,qz,qw,wx,wy,wz,ax,ay,az) to ``path`` or stdout;
    refuses non-finite rows before writing anything (``RuntimeError``: an internal error).

    >>> write_csv(None, np.array([0.0]), np.array([[0, 0, 0, 1.0]]), np.zeros((1, 3)), np.ones((1, 3)))
    t,qx,qy,qz,qw,wx,wy,wz,ax,ay,az
    0,0,0,0,1,0,0,0,1,1,1
    """
    table = np.column_stack([t, q, w, a])
    check_finite("the sampled curve", table)
    if path is not None:  # atomic_output reports errors with the real name
        np.savetxt(path, table, delimiter=",", header=HEADER, comments="", fmt="%.15g")
        return
    try:
        np.savetxt(sys.stdout, table, delimiter=",", header=HEADER, comments="", fmt="%.15g")
    except BrokenPipeError:
        raise
    except OSError as e:  # a full disk
        raise CliError(f"quatcurve eval: standard output: cannot write: {e.strerror or e}") from None


def _check_plot_format(path: str) -> None:
    """``--plot``'s suffix must name a format matplotlib writes (checked before any work)."""
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:
        raise CliError("quatcurve eval: --plot needs matplotlib (pip install 'quatcurve[plot]')") from None
    formats = sorted(FigureCanvasBase.get_supported_filetypes())
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext not in formats:
        got = f"'.{ext}'" if ext else "no suffix"
        raise CliError(f"quatcurve eval: --plot {path}: unknown image format ({got}); "
                       f"use one of {', '.join('.' + f for f in formats)}")


def run(args: argparse.Namespace) -> int:
    """Runs ``quatcurve eval`` for parsed ``args``; returns the exit status.

    >>> import os, tempfile
    >>> from quatcurve.cli import build_parser
    >>> ex = os.path.join(os.path.dirname(__file__), "..", "..", "..", "examples", "keyframes.csv")
    >>> out = os.path.join(tempfile.mkdtemp(), "o.csv")
    >>> run(build_parser().parse_args(["eval", ex, "--samples", "3", "--out", out])) if os.path.exists(ex) else 0
    0
    """
    if getattr(args, "old_frame", None) is not None:
        raise CliError("quatcurve eval: --frame is not an option: the construction form is --form local|global, "
                       "the frame of the written rates --rate-frame body|world")
    if args.plot is not None:
        check_folder(args.plot, "--plot")
        _check_plot_format(args.plot)
    if args.out is not None:
        check_folder(args.out, "--out")
    try:
        kf = read_keyframes(args.file)
    except KeyframeError as e:
        raise CliError(str(e)) from None
    curve = build_curve(kf, args)  # the core refuses spans that overflow, naming times[i]
    t = sample_times(curve.domain, args.samples, args.dt)
    k = curve.kinematics(t, order=2, frame=args.rate_frame)
    written: List[str] = []
    with contextlib.ExitStack() as outputs:  # every file renamed into place only when all are written
        if args.plot:
            from ..plot import plot_curve

            title = f"{args.curve} ({args.form} form) from {args.file}"
            tmp = outputs.enter_context(atomic_output(args.plot, "--plot"))
            plot_curve(curve, tmp, t=t, controls=kf.quats, axis=args.axis, title=title)
            written.append(args.plot)
        if args.out:
            write_csv(outputs.enter_context(atomic_output(args.out)), t, k.q, k.omega, k.alpha)
            written.insert(0, args.out)
        else:
            write_csv(None, t, k.q, k.omega, k.alpha)
    if written:
        rows = "keyframes" if args.curve == "slerp" else "control points" if args.curve != "hermite" else "end states"
        print(f"quatcurve eval: {len(t)} samples of {args.curve} (the {len(kf)} rows are its {rows}); "
              f"wrote {', '.join(written)}", file=sys.stderr)
    return 0
