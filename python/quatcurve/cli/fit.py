"""``quatcurve fit``: a smooth least-squares B-spline through noisy trajectory files."""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from .. import BSpline, ConvergenceError, RigidMotion, io
from . import CliError
from ._args import _float, integer, positive_float
from ._trajectory import Result, add_input_options, add_output_options, add_sampling_options, run_files
from .interpolate import locate_row

__all__ = ["register", "run", "build", "smoothing_arg"]

DESCRIPTION = """\
Read orientation samples from FILE (TUM, EuRoC ground truth, CSV or JSON: see quatcurve.io) and
fit a B-spline of --order (default 4, cubic) with a control every --dt seconds (or --num-control
N): least squares on the orientation residuals, plus --smoothing LAMBDA times the integral of
|dOmega/dt|^2 dt (LAMBDA in s^3; 'auto', the default, chooses it by generalised cross-validation);
positions, when the file has them, on the same knots with the same LAMBDA on |p''|^2; optionally
with gyro samples at their own rate (--gyro IMU.csv: EuRoC imu0/data.csv or a CSV t,wx,wy,wz) and
a robust loss for outliers. Samples are written at the file's own stamps by default, or --samples
N, --sample-dt DT, --at TIMES (outputs: see 'quatcurve interpolate --help').

A fit that does not converge is an error (exit status 2) unless --allow-unconverged.
"""

EXAMPLES = """\
examples:
  quatcurve fit groundtruth.txt --dt 0.05 --smoothing auto --out smooth.csv --plot fit.png
  quatcurve fit data.csv --dt 0.02 --gyro imu0/data.csv --estimate-gyro-bias --loss huber --loss-scale 0.01
  quatcurve fit a.txt b.txt c.txt --dt 0.1 --out-dir out/ --jobs 2
"""


def smoothing_arg(text: str) -> Any:
    """``--smoothing``: a number >= 0 (s^3) or ``auto``.

    >>> smoothing_arg("auto"), smoothing_arg("1e-4")
    ('auto', 0.0001)
    """
    if text == "auto":
        return "auto"
    x = _float(text)
    if x < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 or 'auto', got {x!r}")
    return x


def register(subparsers: Any) -> None:
    """Adds the ``fit`` subcommand.

    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> p.parse_args(["fit", "k.csv", "--dt", "0.05", "--smoothing", "auto"]).smoothing
    'auto'
    """
    p = subparsers.add_parser("fit", help="a smooth least-squares curve through noisy trajectory files",
                              description=DESCRIPTION, epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--dt", type=positive_float(), help="control spacing (seconds)")
    g.add_argument("--num-control", type=integer(2, 10**7), metavar="N", help="number of control rotations")
    p.add_argument("--order", type=integer(2, 8), default=4, help="B-spline order (default: 4, cubic)")
    p.add_argument("--smoothing", type=smoothing_arg, default="auto", metavar="LAMBDA|auto",
                   help="weight of the integral of |dOmega/dt|^2 dt (s^3; positions: of |p''|^2 dt), or auto: "
                        "chosen by generalised cross-validation (default)")
    p.add_argument("--loss", choices=("linear", "huber", "cauchy"), default="linear",
                   help="robust loss on the orientation residuals (scipy.optimize.least_squares' meaning)")
    p.add_argument("--loss-scale", type=positive_float(), default=1.0, metavar="C", help="loss scale (rad)")
    p.add_argument("--gyro", metavar="IMU.csv", help="gyro samples: EuRoC imu0/data.csv, or a CSV t,wx,wy,wz")
    p.add_argument("--gyro-weight", type=positive_float(), default=1.0, metavar="W",
                   help="weight of the gyro residuals (s: rad/s against rad)")
    p.add_argument("--estimate-gyro-bias", action="store_true", help="fit a constant gyro bias (reported)")
    p.add_argument("--max-iterations", type=integer(1, 10**6), default=50, metavar="N")
    p.add_argument("--allow-unconverged", action="store_true", help="write the result even if the fit did not converge")
    add_sampling_options(p, "--sample-dt")
    add_output_options(p)
    p.set_defaults(func=run)


def _gyro(path: str, traj: io.Trajectory, domain: Any) -> tuple:
    """Gyro samples of ``path`` inside the curve's domain: ``(times since traj.offset_ns, ω)``."""
    try:
        imu = io.read_imu(path)
    except ValueError as e:
        raise CliError(str(e)) from None
    rel = (imu.stamps_ns() - np.int64(traj.offset_ns)) / io.NS
    inside = (rel >= domain[0]) & (rel <= domain[1])
    if not inside.any():
        raise CliError(f"--gyro {path}: no gyro sample inside the trajectory's time range")
    return rel[inside], imu.angular_velocity[inside]


def build(traj: io.Trajectory, args: argparse.Namespace) -> Result:
    """The fitted curve of one trajectory."""
    a, b = float(traj.times[0]), float(traj.times[-1])
    if len(traj) < 2 or not b > a:
        raise CliError(locate_row(traj, f"need at least 2 samples at different times, got {len(traj)}"))
    n = args.num_control
    if n is None:
        n = max(1, math.ceil((b - a) / args.dt - 1e-9)) + args.order - 1
    kw = dict(num_control=n, order=args.order, smoothing=args.smoothing, loss=args.loss, loss_scale=args.loss_scale,
              max_iterations=args.max_iterations, allow_unconverged=args.allow_unconverged)
    if args.inertia is not None and args.smoothing != 0:
        kw.update(energy="torque", inertia=args.inertia)
    if args.gyro is not None:
        gt, gw = _gyro(args.gyro, traj, (a, b))
        kw.update(angular_velocities=gw, gyro_times=gt, gyro_weight=args.gyro_weight,
                  estimate_gyro_bias=args.estimate_gyro_bias)
    position = None
    try:
        if traj.positions is not None:  # both halves on the same knots, the same smoothing
            motion, rep = RigidMotion.fit(traj.times, traj.positions, traj.rotations, **kw)
            curve, position = motion.orientation_curve, motion.position_curve
        else:
            curve, rep = BSpline.fit(traj.times, traj.rotations, **kw)
    except ConvergenceError as e:
        raise CliError(locate_row(traj, f"{e} (--allow-unconverged writes it anyway, --max-iterations to go on)")) from None
    except ValueError as e:
        raise CliError(locate_row(traj, str(e))) from None
    residuals = (curve(traj.times).inv() * traj.rotations).as_rotvec()
    note = f"{len(traj)} samples, {n} controls, rms {rep.rms_orientation:.3g} rad, {rep.iterations} iterations"
    lam = getattr(rep, "smoothing", None)
    if args.smoothing == "auto" and lam is not None:
        note += f", smoothing {lam:.3g} s^3 (GCV, {getattr(rep, 'effective_dof', float('nan')):.4g} effective dof)"
    if args.estimate_gyro_bias:
        note += f", gyro bias {np.round(np.asarray(rep.gyro_bias), 6).tolist()} rad/s"
    if not rep.converged:
        note += " (NOT converged)"
    if position is not None:
        note += f", position rms {rep.rms_position:.3g}"
    return Result(curve, position, note, residuals)


def run(args: argparse.Namespace) -> int:
    """Runs ``quatcurve fit`` for parsed ``args``."""
    return run_files(args, build, "quatcurve fit")
