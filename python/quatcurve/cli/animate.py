"""``quatcurve animate``: a rigid motion from keyframe poses, written as a glTF animation or a GIF."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, List, Tuple

import numpy as np

from . import CliError

__all__ = ["register", "run", "build_motion"]

DESCRIPTION = """\
Read keyframe poses from KEYFRAMES, build a rigid motion through them and write it as a glTF 2.0
animation (.glb binary or .gltf) that any viewer or DCC tool (Blender, three.js, ...) plays, or
as an animated GIF.

KEYFRAMES is a CSV or JSON keyframe file like `quatcurve eval` reads, with position columns:
  t               time
  x,y,z           position
  qx,qy,qz,qw     quaternion, scalar-last, or rx,ry,rz rotation vector (rad)
or a .glb/.gltf file whose first animation's translation/rotation keyframes are read back.

--curve interp (default): the motion passes through every keyframe: interpolating B-splines of
--order (default 4, cubic; 3..6) in R^3 and SO(3) on the same knots, natural ends, C^(order-2).
--curve hermite: through every keyframe, C1 piecewise Hermite with estimated rates.
--curve bspline: the rows are control poses of uniform B-splines of --order (times uniformly
spaced), phantom ends.

The glTF node carries a mesh (--mesh OBJ/PLY/GLB in body coordinates, default a box) and is
animated by sampled translation + rotation channels (LINEAR), at least --fps samples per time
unit and dense enough that consecutive rotations differ by at most 20 degrees. The file is read
back and checked. --csv also writes the sampled motion (t,x,y,z,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz).
"""

EXAMPLES = """\
examples:
  quatcurve animate poses.csv --out motion.glb
  quatcurve animate poses.json --out motion.gif --frames 60
  quatcurve animate motion.glb --out resampled.glb --fps 60 --csv samples.csv
"""


def register(subparsers: Any) -> None:
    """Adds the ``animate`` subcommand."""
    p = subparsers.add_parser(
        "animate",
        help="rigid motion through keyframe poses -> glTF animation (.glb/.gltf) or animated GIF",
        description=DESCRIPTION,
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("keyframes", metavar="KEYFRAMES", help="keyframe poses: .csv, .json, .glb or .gltf")
    p.add_argument("--out", required=True, metavar="OUT", help="output: .glb, .gltf or .gif")
    p.add_argument("--curve", choices=("interp", "hermite", "bspline"), default="interp",
                   help="interp: B-splines through the keyframes (default); hermite: C1 through them; "
                        "bspline: rows are control poses")
    p.add_argument("--order", type=int, default=4, help="interp/bspline: order k = degree + 1 (default 4)")
    p.add_argument("--fps", type=float, default=30.0, help="glTF: samples per time unit, at least (default 30)")
    p.add_argument("--frames", type=int, default=48, help="GIF: number of frames (default 48)")
    p.add_argument("--mesh", metavar="MESH", help="body mesh (.obj, .ply, .glb) in body coordinates (default: a box)")
    p.add_argument("--csv", metavar="OUT.csv", help="also write the sampled motion as CSV")
    p.set_defaults(func=run)


def _read(path: str) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    from ..export import read_gltf_animation
    from ..keyframes import KeyframeError, read_keyframes

    if path.lower().endswith((".glb", ".gltf")):
        try:
            k = read_gltf_animation(path)
        except (OSError, ValueError, KeyError, IndexError) as e:
            raise CliError(f"{path}: {e}") from None
        return k.times, k.positions, k.quats
    try:
        kf = read_keyframes(path)
    except KeyframeError as e:
        raise CliError(str(e)) from None
    if kf.xyz is None:
        raise CliError(f"{path}: missing position columns x,y,z (needed by animate)")
    return kf.t, kf.xyz, kf.quats


def build_motion(t: np.ndarray, p: np.ndarray, q: np.ndarray, curve: str = "interp", order: int = 4) -> Any:
    """The :class:`quatcurve.RigidMotion` for ``--curve`` from keyframe arrays.

    >>> import numpy as np
    >>> m = build_motion(np.array([0.0, 1.0, 2.0]), np.eye(3), np.tile([0, 0, 0, 1.0], (3, 1)))
    >>> m.domain
    (0.0, 2.0)
    """
    from ..motion import RigidMotion

    if curve == "bspline":
        if len(t) < 2:
            raise ValueError(f"positions has {len(t)} elements, at least 2 are needed")
        dt = float(t[1] - t[0])
        if not dt > 0 or not np.allclose(np.diff(t), dt, rtol=1e-9, atol=1e-12 * max(1.0, abs(dt))):
            raise ValueError("times must be uniformly spaced for --curve bspline")
        return RigidMotion.bspline(p, q, order=order, t0=float(t[0]), dt=dt)
    if curve == "hermite":
        return RigidMotion.hermite_spline(t, p, q)
    return RigidMotion.interpolate(t, p, q, order=order)


def _mesh(path: str) -> Tuple[np.ndarray, np.ndarray]:
    from ..export import read_mesh

    try:
        return read_mesh(path)
    except (OSError, ValueError, KeyError, IndexError) as e:
        raise CliError(f"{path}: cannot read a mesh: {e}") from None


def run(args: argparse.Namespace) -> int:
    """Runs ``quatcurve animate``."""
    from ..export import box_mesh, write_gltf_animation, write_motion_csv

    out = Path(args.out)
    kind = out.suffix.lower()
    if kind not in (".glb", ".gltf", ".gif"):
        raise CliError(f"--out must end in .glb, .gltf or .gif, got {args.out!r}")
    t, p, q = _read(args.keyframes)
    try:
        motion = build_motion(t, p, q, args.curve, args.order)
    except ValueError as e:
        raise CliError(f"{args.keyframes}: {e}") from None
    verts, faces = _mesh(args.mesh) if args.mesh else box_mesh()
    written: List[str] = []
    try:
        if kind == ".gif":
            from ..report.motion import write_gif

            if args.frames < 2:
                raise CliError(f"--frames must be at least 2, got {args.frames}")
            write_gif(out, motion, verts, faces, frames=args.frames)
            n = args.frames
        else:
            if not (np.isfinite(args.fps) and args.fps > 0):
                raise CliError(f"--fps must be positive, got {args.fps}")
            k = write_gltf_animation(out, motion, fps=args.fps, mesh=(verts, faces))
            n = len(k.times)
        written.append(str(out))
        if args.csv:
            a, b = motion.domain
            write_motion_csv(args.csv, motion, np.linspace(a, b, max(n, 2)))
            written.append(args.csv)
    except OSError as e:
        raise CliError(f"{e.filename or args.out}: cannot write: {e.strerror or e}") from None
    print(f"quatcurve animate: {len(t)} keyframes, {n} samples; wrote {', '.join(written)}", file=sys.stderr)
    return 0
