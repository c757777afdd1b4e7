"""What ``quatcurve interpolate`` and ``quatcurve fit`` share: reading trajectory files
(:mod:`quatcurve.io`), the sample times, the outputs (CSV with rates, TUM, EuRoC, glb), torque,
and running many files at once.

Times: the files' absolute stamps stay exact (:class:`quatcurve.io.Trajectory` keeps an integer
nanosecond offset); curves are built on the seconds since the first stamp, and every output
carries absolute stamps again.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import math
import os
import sys
from dataclasses import dataclass
from typing import Any, Callable, List, Optional, Sequence, Tuple

import numpy as np

from .. import dynamics, io
from ..keyframes import DECIMAL, KeyframeError
from . import CliError
from ._args import MAX_SAMPLES, _float, integer, positive_float
from ._output import atomic_output, check_finite, check_folder

__all__ = ["add_input_options", "add_sampling_options", "add_output_options", "read_input", "end_condition",
           "inertia_arg", "Result", "run_files"]

OUT_FORMATS = ("csv", "tum", "euroc", "glb")
_SUFFIX = {"csv": ".csv", "tum": ".txt", "euroc": ".csv", "glb": ".glb"}


def add_input_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", metavar="FILE", nargs="+",
                   help="trajectory files: TUM, EuRoC ground truth, CSV or JSON (several: see --out-dir)")
    p.add_argument("--format", choices=io.FORMATS, default="auto",
                   help="input format (default: auto, decided from the text)")
    p.add_argument("--duplicates", choices=io.DUPLICATES, default="raise",
                   help="rows with the same time stamp: raise (default), drop (keep the first), average")
    p.add_argument("--euler", metavar="SEQ", help="CSV input: rotations as Euler angles e1,e2,e3 in scipy's "
                   "sequence SEQ (e.g. zyx, ZYX), radians unless --degrees")
    p.add_argument("--degrees", action="store_true", help="--euler angles are in degrees")


def add_sampling_options(p: argparse.ArgumentParser, dt_flag: str) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--samples", type=integer(2, MAX_SAMPLES), metavar="N",
                   help=f"N evenly spaced samples over the domain, 2..{MAX_SAMPLES}")
    g.add_argument(dt_flag, dest="sample_dt", type=positive_float(), metavar="DT",
                   help="a sample every DT seconds from the first stamp (the last stamp included)")
    g.add_argument("--at", metavar="TIMES", help="sample at the time stamps of the file TIMES (one per line, "
                   "first field; the same unit and origin as the input's stamps: seconds, EuRoC ns)")


def add_output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", metavar="OUT", help="output file (one input; default: CSV on standard output)")
    p.add_argument("--out-dir", metavar="DIR", help="write one output per input here, named after it")
    p.add_argument("--out-format", choices=OUT_FORMATS,
                   help="csv (rates and torque columns; default), tum, euroc (poses: need positions), "
                        "glb (a glTF animation); default from --out's suffix")
    p.add_argument("--rate-frame", choices=("body", "world"), default="body",
                   help="frame of the written angular velocity/acceleration (default: body)")
    p.add_argument("--inertia", metavar="Ixx,Iyy,Izz[,Ixy,Ixz,Iyz]", type=inertia_arg,
                   help="body inertia tensor (kg m^2): adds torque columns tx,ty,tz and prints peak |tau| "
                        "and the integral of |tau|^2 dt")
    p.add_argument("--plot", metavar="OUT.png", help="plot the result (one input; matplotlib)")
    p.add_argument("--jobs", type=integer(1, 256), default=1, metavar="N",
                   help="process N files at once (default: 1)")


def inertia_arg(text: str) -> np.ndarray:
    """``Ixx,Iyy,Izz[,Ixy,Ixz,Iyz]`` as a symmetric 3×3 tensor (argparse ``type=``).

    >>> inertia_arg("1,2,3,0.1,0,0")[0].tolist()
    [1.0, 0.1, 0.0]
    """
    items = [s.strip() for s in text.split(",")]
    if len(items) not in (3, 6):
        raise argparse.ArgumentTypeError(f"expected 3 or 6 comma-separated numbers, got {len(items)}")
    v = [_float(s) for s in items]
    xx, yy, zz = v[:3]
    xy, xz, yz = v[3:] if len(v) == 6 else (0.0, 0.0, 0.0)
    m = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    if np.linalg.eigvalsh(m).min() <= 0:
        raise argparse.ArgumentTypeError("the inertia tensor must be positive definite")
    return m


def end_condition(text: str, flag: str) -> Any:
    """``natural``, ``periodic`` or ``clamped:wx,wy,wz`` as :meth:`BSpline.interpolate` takes it.

    >>> end_condition("clamped:0,0,1.5", "--start")
    ('clamped', [0.0, 0.0, 1.5])
    """
    if text in ("natural", "periodic"):
        return text
    if text.startswith("clamped:"):
        items = [s.strip() for s in text[len("clamped:"):].split(",")]
        if len(items) != 3:
            raise CliError(f"{flag} {text}: clamped needs three body rates wx,wy,wz (rad/s)")
        try:
            return ("clamped", [_float(s) for s in items])
        except argparse.ArgumentTypeError as e:
            raise CliError(f"{flag} {text}: {e}") from None
    raise CliError(f"{flag} {text}: expected natural, periodic or clamped:wx,wy,wz")


def read_input(path: str, args: argparse.Namespace) -> io.Trajectory:
    try:
        return io.read_trajectory(path, format=args.format, duplicates=args.duplicates, euler=args.euler,
                                  degrees=args.degrees)
    except KeyframeError as e:
        raise CliError(str(e)) from None
    except ValueError as e:
        raise CliError(f"{path}: {e}") from None


def _read_stamps(path: str, unit_ns: int) -> Tuple[List[int], List[int]]:
    """The first field of every line of ``path`` as exact integer ns (``unit_ns`` per unit of the
    file), with the lines; ``#`` comments, blank lines and one non-numeric header line first are
    skipped."""
    from ..keyframes import _read_text

    try:
        text = _read_text(path, io.MAX_TRAJECTORY_BYTES, "time stamp")
    except KeyframeError as e:
        raise CliError(f"--at: {e}") from None
    stamps: List[int] = []
    lines: List[int] = []
    header_seen = False
    for i, line in enumerate(text.split("\n"), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        first = s.replace(",", " ").split()[0]
        if not DECIMAL.fullmatch(first) and not stamps and not header_seen:
            header_seen = True
            continue
        try:
            stamps.append(io.stamp_ns(first, unit_ns))
        except ValueError as e:
            raise CliError(f"{path}:{i}:1: --at: the time stamp {e}") from None
        lines.append(i)
    if not stamps:
        raise CliError(f"{path}: --at: no time stamps")
    return stamps, lines


def sample_times(traj: io.Trajectory, domain: Tuple[float, float], args: argparse.Namespace,
                 euroc: bool) -> Tuple[np.ndarray, np.ndarray]:
    """``(t, stamps_ns)``: the sample times in seconds since ``traj.offset_ns`` and the same as
    exact absolute stamps. Default: the input's own stamps."""
    a, b = domain
    if args.at is not None:
        ns, lines = _read_stamps(args.at, 1 if euroc else io.NS)
        t = np.array([(v - traj.offset_ns) / io.NS for v in ns], dtype=float)  # exact integers, one rounding
        for j in range(len(t)):
            if not a <= t[j] <= b:
                raise CliError(f"{args.at}:{lines[j]}:1: --at: time {t[j]:.9g} s after the first stamp is outside "
                               f"the curve's domain [{a:g}, {b:.9g}]")
            if j and not t[j] > t[j - 1]:
                raise CliError(f"{args.at}:{lines[j]}:1: --at: time stamps must be strictly increasing")
        return t, np.array(ns, dtype=np.int64)
    if args.samples is not None:
        t = np.linspace(a, b, args.samples)
    elif args.sample_dt is not None:
        steps = (b - a) / args.sample_dt
        if not steps < MAX_SAMPLES:
            raise CliError(f"--dt {args.sample_dt:g} gives more than {MAX_SAMPLES} samples over [{a:g}, {b:g}] s")
        t = a + args.sample_dt * np.arange(int(math.floor(steps + 1e-9)) + 1)
        if not np.isclose(t[-1], b, rtol=0, atol=1e-9 * max(1.0, abs(b))):
            t = np.append(t, b)
        t[-1] = min(t[-1], b)
    else:
        return traj.times, traj.stamps_ns()
    return t, traj.offset_ns + np.rint(t * io.NS).astype(np.int64)


@dataclass
class Result:
    """What a subcommand built from one file: the orientation curve, an optional position
    curve, and a summary line for stderr."""

    curve: Any
    position: Any = None
    summary: str = ""
    residuals: Optional[np.ndarray] = None  # (n, 3) orientation residuals at the data (fit), for --plot


def _out_format(args: argparse.Namespace, out: Optional[str]) -> str:
    if args.out_format is not None:
        return args.out_format
    low = (out or "").lower()
    if low.endswith(".glb"):
        return "glb"
    if low.endswith(".txt") or low.endswith(".tum"):
        return "tum"
    return "csv"


def write_output(out: Optional[str], fmt: str, traj: io.Trajectory, res: Result, t: np.ndarray,
                 stamps: np.ndarray, args: argparse.Namespace) -> str:
    """Writes the samples of ``res`` at ``t`` (stamps ``stamps``) to ``out`` (None: stdout);
    returns the torque summary (empty without --inertia)."""
    k = res.curve.kinematics(t, order=2, frame=args.rate_frame)
    pos = vel = None
    if res.position is not None:
        pos, vel = res.position(t), res.position(t, 1)
    cols = {}
    names = [("wx", "wy", "wz"), ("ax", "ay", "az")]
    for (nx, ny, nz), v in zip(names, (k.omega, k.alpha)):
        cols.update({nx: v[:, 0], ny: v[:, 1], nz: v[:, 2]})
    if vel is not None:
        cols.update(vx=vel[:, 0], vy=vel[:, 1], vz=vel[:, 2])
    torque_note = ""
    if args.inertia is not None:
        tau = dynamics.torque(res.curve, t, args.inertia, frame=args.rate_frame)
        cols.update(tx=tau[:, 0], ty=tau[:, 1], tz=tau[:, 2])
        peak, at = dynamics.peak_torque(res.curve, args.inertia)
        energy = dynamics.torque_energy(res.curve, args.inertia)
        torque_note = f"; peak |tau| {peak:.6g} N m at {at:.6g} s, integral |tau|^2 dt {energy:.6g} N^2 m^2 s"
    for v in cols.values():
        check_finite("the sampled curve", v)
    from scipy.spatial.transform import Rotation

    rel_ns = stamps - np.int64(traj.offset_ns)
    rel = rel_ns / io.NS
    tr = io.Trajectory(rel, Rotation.from_quat(k.q), pos, traj.offset_ns, cols if fmt == "csv" else {},
                       rel_ns.astype(np.int64))
    if fmt in ("tum", "euroc") and pos is None:
        raise CliError(f"--out-format {fmt}: the input has no positions (TUM and EuRoC files are poses)")
    if out is None:
        if fmt == "glb":
            raise CliError("--out-format glb needs --out FILE.glb")
        import tempfile

        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "out" + _SUFFIX[fmt])
            io.write_trajectory(p, tr, format=fmt)
            sys.stdout.write(open(p).read())
        return torque_note
    with atomic_output(out) as tmp:
        if fmt == "glb":
            from ..export import write_gltf_animation
            from ..motion import PositionCurve, RigidMotion

            a, b = res.curve.domain
            position = res.position if res.position is not None else PositionCurve.bspline(
                np.zeros((2, 3)), order=2, knots=[a, a, b, b])  # orientation only: the node stays at the origin
            write_gltf_animation(tmp, RigidMotion(position, res.curve))
        else:
            io.write_trajectory(tmp, tr, format=fmt)
    return torque_note


def _target(path: str, args: argparse.Namespace, fmt: str) -> Optional[str]:
    if args.out_dir is None:
        return args.out
    stem = os.path.splitext(os.path.basename(path))[0]
    return os.path.join(args.out_dir, stem + _SUFFIX[fmt])


def _one(build: Callable[[io.Trajectory, argparse.Namespace], Result], path: str, args: argparse.Namespace,
         prog: str) -> str:
    fmt = _out_format(args, args.out)
    out = _target(path, args, fmt)
    traj = read_input(path, args)
    res = build(traj, args)
    t, stamps = sample_times(traj, res.curve.domain, args, euroc=traj._format == "euroc")
    note = write_output(out, fmt, traj, res, t, stamps, args)
    if args.plot is not None:
        from ..plot import plot_trajectory

        with atomic_output(args.plot, "--plot") as tmp:
            plot_trajectory(res.curve, traj, tmp, position=res.position, residuals=res.residuals,
                            title=f"{prog} {os.path.basename(path)}")
    wrote = f"; wrote {out}" if out else ""
    return f"{prog}: {path}: {res.summary}, {len(t)} samples{note}{wrote}"


def run_files(args: argparse.Namespace, build: Callable[[io.Trajectory, argparse.Namespace], Result], prog: str) -> int:
    """Runs ``build`` on every input file (``--jobs`` at once); one summary line per file on
    stderr; exit status 2 when any file failed (the others are still written)."""
    files: Sequence[str] = args.files
    if len(files) > 1 and args.out_dir is None:
        raise CliError(f"{prog}: {len(files)} input files need --out-dir DIR (one output per input)")
    if args.out_dir is not None:
        if args.out is not None:
            raise CliError(f"{prog}: give --out or --out-dir, not both")
        if not os.path.isdir(args.out_dir):
            raise CliError(f"--out-dir {args.out_dir}: no such folder")
    if args.out is not None:
        check_folder(args.out, "--out")
    if args.plot is not None:
        if len(files) > 1:
            raise CliError(f"{prog}: --plot takes one input file")
        check_folder(args.plot, "--plot")
    if args.at is not None and not os.path.isfile(args.at):
        raise CliError(f"--at {args.at}: no such file")
    if args.jobs == 1 or len(files) == 1:
        outcomes = [_guarded(build, f, args, prog) for f in files]
    else:
        with concurrent.futures.ProcessPoolExecutor(max_workers=min(args.jobs, len(files))) as pool:
            outcomes = list(pool.map(_guarded, [build] * len(files), files, [args] * len(files), [prog] * len(files)))
    if len(files) == 1 and not outcomes[0][0]:
        raise CliError(outcomes[0][1])  # one line, printed by the boundary
    failed = 0
    for ok, line in outcomes:
        print(line, file=sys.stderr)
        failed += not ok
    if failed:
        print(f"{prog}: {failed} of {len(files)} files failed", file=sys.stderr)
    return 2 if failed else 0


def _guarded(build: Callable, path: str, args: argparse.Namespace, prog: str) -> Tuple[bool, str]:
    try:
        return True, _one(build, path, args, prog)
    except CliError as e:
        return False, str(e)
