"""``quatcurve animate``: a rigid motion from keyframe poses, written as a glTF animation or a GIF."""

from __future__ import annotations

import argparse
import contextlib
import struct
import sys
from pathlib import Path
from typing import Any, List, Tuple

import numpy as np

from . import CliError
from ._args import MAX_FRAMES, MAX_SAMPLES, integer, positive_float
from ._locate import locate
from ._output import atomic_output, check_finite, check_folder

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
unit and dense enough that a viewer's slerp stays within 1e-4 rad of the motion. The file is read
back and checked. --csv also writes the sampled motion (t,x,y,z,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz).

At most 1000000 glTF samples and 1000 GIF frames. Errors: one line on stderr, exit status 2
for bad input (FILE:LINE:COL: for a position in a CSV/JSON keyframe file), 1 for an internal
error. Output files are written whole or not at all.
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
    p.add_argument("--order", type=integer(), default=4, help="interp/bspline: order k = degree + 1 (default 4)")
    p.add_argument("--fps", type=positive_float(), default=30.0,
                   help=f"glTF: samples per time unit, at least (> 0, default 30; at most {MAX_SAMPLES} samples in all)")
    p.add_argument("--frames", type=integer(2, MAX_FRAMES), default=48,
                   help=f"GIF: number of frames, 2..{MAX_FRAMES} (default 48)")
    p.add_argument("--mesh", metavar="MESH", help="body mesh (.obj, .ply, .glb) in body coordinates (default: a box)")
    p.add_argument("--csv", metavar="OUT.csv", help="also write the sampled motion as CSV")
    p.set_defaults(func=run)


def _read(path: str) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Any]:
    """Times, positions, quaternions and the :class:`Keyframes` (None for glTF: no lines)."""
    from ..export import read_gltf_animation
    from ..keyframes import KeyframeError, read_keyframes

    if path.lower().endswith((".glb", ".gltf")):
        try:
            k = read_gltf_animation(path)
        except (OSError, ValueError, KeyError, IndexError, TypeError, struct.error) as e:
            raise CliError(f"{path}: cannot read a glTF animation: {e}") from None
        return k.times, k.positions, k.quats, None
    try:
        kf = read_keyframes(path)
    except KeyframeError as e:
        raise CliError(str(e)) from None
    if kf.xyz is None:
        raise CliError(str(kf.error(0, "t", "missing position columns x,y,z (needed by animate)")))
    return kf.t, kf.xyz, kf.quats, kf


_FLOAT32_MAX = 3.4e38


def _fits_float32(path: str, kf: Any, t: np.ndarray, p: np.ndarray) -> None:
    """glTF stores float32: times and positions beyond its range cannot be written."""
    for name, a, column in (("t", t[:, None], "t"), ("x,y,z", p, "x")):
        big = np.nonzero((np.abs(a) > _FLOAT32_MAX).any(axis=1))[0]
        if big.size:
            msg = f"{name} beyond the float32 range of glTF (|value| > {_FLOAT32_MAX:g})"
            raise CliError(str(kf.error(int(big[0]), column, msg)) if kf is not None else f"{path}: {msg}")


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
        verts, faces = read_mesh(path)
    except (OSError, ValueError, KeyError, IndexError, TypeError, struct.error) as e:
        msg = str(e)  # the mesh readers' errors start with the path already
        raise CliError(msg if msg.startswith(str(path)) else f"{path}: cannot read a mesh: {msg}") from None
    verts, faces = np.asarray(verts, dtype=float), np.asarray(faces)
    bad_v = np.nonzero(~np.isfinite(verts).all(axis=1))[0] if verts.ndim == 2 else [0]
    if len(bad_v):
        raise CliError(f"{path}: vertex {int(bad_v[0])} is not finite")
    bad_f = np.nonzero(((faces < 0) | (faces >= len(verts))).any(axis=1))[0] if faces.ndim == 2 else [0]
    if len(bad_f):
        raise CliError(f"{path}: face {int(bad_f[0])} refers to a vertex that does not exist ({len(verts)} vertices)")
    return verts, faces


def _write_gltf(out: str, motion: Any, fps: float, mesh: Tuple[np.ndarray, np.ndarray]) -> int:
    """Writes the glTF file ``out``; returns the number of samples."""
    from ..export import write_gltf_animation

    a, b = motion.domain
    if not (b - a) * fps < MAX_SAMPLES:
        raise CliError(f"quatcurve animate: --fps {fps:g} over [{a:g}, {b:g}] gives more than {MAX_SAMPLES} "
                       "samples; pass a smaller --fps")
    k = write_gltf_animation(out, motion, fps=fps, mesh=mesh)
    check_finite("the sampled motion", k.times, k.positions, k.quats)
    if len(k.times) > MAX_SAMPLES:
        raise CliError(f"quatcurve animate: the motion turns too fast for {MAX_SAMPLES} glTF samples "
                       "(keys within 1e-4 rad of it)")
    return len(k.times)


def _write_gif(out: str, motion: Any, frames: int, mesh: Tuple[np.ndarray, np.ndarray]) -> int:
    from ..report.motion import write_gif

    a, b = motion.domain
    p, r = motion.pose(np.linspace(a, b, frames))
    check_finite("the sampled motion", p, r.as_quat())
    write_gif(out, motion, mesh[0], mesh[1], frames=frames)
    return frames


def _write_csv(path: str, motion: Any, n: int) -> None:
    from ..export import write_motion_csv

    a, b = motion.domain
    write_motion_csv(path, motion, np.linspace(a, b, min(max(n, 2), MAX_SAMPLES)))
    with open(path, encoding="ascii") as f:  # %.17g writes NaN as nan and inf as inf
        text = f.read().lower()
    if "nan" in text or "inf" in text:
        raise RuntimeError("the sampled motion is not finite; nothing was written")


def run(args: argparse.Namespace) -> int:
    """Runs ``quatcurve animate``."""
    from ..export import box_mesh

    kind = Path(args.out).suffix.lower()
    if kind not in (".glb", ".gltf", ".gif"):
        raise CliError(f"quatcurve animate: --out must end in .glb, .gltf or .gif, got {args.out!r}")
    check_folder(args.out, "--out")
    if args.csv:
        check_folder(args.csv, "--csv")
    verts, faces = _mesh(args.mesh) if args.mesh else box_mesh()
    t, p, q, kf = _read(args.keyframes)
    if kind != ".gif":
        _fits_float32(args.keyframes, kf, t, p)
    try:
        motion = build_motion(t, p, q, args.curve, args.order)
    except ValueError as e:
        msg = str(e)
        if msg.startswith("order"):
            raise CliError(f"quatcurve animate: --order: {msg}") from None
        raise CliError(str(locate(kf, msg)) if kf is not None else f"{args.keyframes}: {msg}") from None
    with contextlib.ExitStack() as outputs:  # every file renamed into place only when all are written
        out = outputs.enter_context(atomic_output(args.out))
        if kind == ".gif":
            n = _write_gif(out, motion, args.frames, (verts, faces))
        else:
            n = _write_gltf(out, motion, args.fps, (verts, faces))
        if args.csv:
            _write_csv(outputs.enter_context(atomic_output(args.csv, "--csv")), motion, n)
    written = [args.out] + ([args.csv] if args.csv else [])
    print(f"quatcurve animate: {len(t)} keyframes, {n} samples; wrote {', '.join(written)}", file=sys.stderr)
    return 0
