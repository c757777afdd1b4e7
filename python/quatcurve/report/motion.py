"""Figures 7–10 of the paper (§6.2, rigid motions), regenerated from the library, and their
report sections.

Each ``figure*`` function writes its files into ``outdir`` and returns their paths; ``write_all``
writes all of them. They use matplotlib (Agg) and pillow (for the GIF) and take a few seconds
together. :func:`write_gif` is also what ``quatcurve animate --out x.gif`` calls.

- Figure 7: the boomerang — one Hermite position curve and one Hermite quaternion curve with
  large end angular velocities (many revolutions): a strip of posed frames plus the spin rate,
  and an animated GIF.
- Figure 8: a rigid motion along cubic B-splines (R³ and SO(3)) with six control poses.
- Figure 9: a sweep surface of a 2-D cross-section along that motion (also written as ``.glb``).
- Figure 10: B-spline interpolation of six keyframe poses (keyframes drawn darker).
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Sequence, Tuple, Union

import numpy as np
from scipy.spatial.transform import Rotation

from ..export import box_mesh, write_glb
from ..motion import RigidMotion, sweep
from . import Context, Section, html_table, section
from ._common import figure
from .figures import _img

__all__ = [
    "boomerang_motion",
    "six_pose_motion",
    "six_keyframes",
    "cross_section",
    "figure7_boomerang",
    "figure8_bspline_motion",
    "figure9_sweep",
    "figure10_interpolation",
    "write_gif",
    "write_all",
]

PathLike = Union[str, Path]
_LIGHT = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])


# --------------------------------------------------------------------------------------------
# The examples (data)
# --------------------------------------------------------------------------------------------
def boomerang_motion() -> RigidMotion:
    """Figure 7's motion over t ∈ [0, 2] s: a Hermite position curve that leaves the origin and
    comes back, and a Hermite quaternion curve spinning at 30 rad/s about the body normal at both
    ends. ``revolutions`` counts whole turns along the middle increment ω̂_2, which for these ends
    points along −z: −4 makes the spin keep its sense, 30–31 rad/s throughout, about 9.7
    revolutions in 2 s (0 would give about 6 with a slow-down in the middle)."""
    tilt_a = Rotation.from_euler("x", 25, degrees=True)
    tilt_b = Rotation.from_euler("xy", [-20, 15], degrees=True)
    return RigidMotion.hermite(
        positions=[[0.0, 0.0, 0.0], [0.3, -0.3, 0.0]],
        rotations=Rotation.concatenate([tilt_a, tilt_b]),
        velocities=[[5.0, 5.0, 1.2], [-5.0, 5.0, -1.2]],
        angular_velocities=[[0.0, 0.0, 30.0], [0.0, 0.0, 30.0]],
        times=(0.0, 2.0),
        revolutions=-4,
    )


def _boomerang_outline() -> np.ndarray:
    """A boomerang's outline in the body x–y plane (closed polygon, counter-clockwise)."""
    s = np.linspace(0.0, 1.0, 9)
    arm = np.deg2rad(50.0)
    a = np.c_[np.cos(arm) * s, np.sin(arm) * s] * 0.9
    b = np.c_[np.cos(-arm) * s, np.sin(-arm) * s][::-1] * 0.9
    outer = np.vstack([b, a])
    inner = outer[::-1] * 0.72 + np.array([0.12, 0.0])
    poly = np.vstack([outer, inner[1:-1]])
    return (poly - poly.mean(axis=0)) * 0.4


def six_pose_motion() -> Tuple[RigidMotion, np.ndarray, Rotation]:
    """Figure 8's motion: uniform cubic B-splines in R³ and SO(3) with six control poses
    (phantom ends, so it starts at pose 0 and ends at pose 5, t ∈ [0, 5]). Returns the motion and
    the control positions and rotations. The body z axis roughly follows the path (so a profile in
    the body x–y plane sweeps a tube) and the body twists about it."""
    p = np.array([[0.0, 0.0, 0.0], [1.5, 1.6, 1.4], [3.0, -1.0, 2.6], [4.2, 1.8, 0.2], [5.6, -0.6, 1.8],
                  [7.0, 1.0, 1.0]])
    d = np.gradient(p, axis=0)
    rots = []
    for i, di in enumerate(d):
        align, _ = Rotation.align_vectors([di], [[0.0, 0.0, 1.0]])
        rots.append(align * Rotation.from_rotvec([0.0, 0.0, 0.5 * i]))
    r = Rotation.concatenate(rots)
    return RigidMotion.bspline(p, r, order=4), p, r


def six_keyframes() -> Tuple[np.ndarray, np.ndarray, Rotation]:
    """Figure 10's six keyframe poses ``(times, positions, rotations)``."""
    t = np.array([0.0, 1.0, 2.2, 3.0, 4.1, 5.0])
    p = np.array([[0.0, 0.0, 0.0], [1.4, 1.2, 0.4], [3.0, 1.5, 1.5], [4.4, 0.2, 1.0], [5.5, -0.8, 0.2],
                  [7.0, 0.3, 0.8]])
    r = Rotation.from_euler("zyx", [[0, 0, 0], [60, 20, 10], [150, -10, 60], [200, 30, -20], [260, 10, 40],
                                    [330, -20, 0]], degrees=True)
    return t, p, r


def cross_section(points: int = 24) -> np.ndarray:
    """Figure 9's 2-D cross-section: a four-lobed rounded profile (counter-clockwise, not closed
    by a repeated point)."""
    a = np.linspace(0.0, 2.0 * np.pi, points, endpoint=False)
    rad = 0.28 * (1.0 + 0.35 * np.cos(4.0 * a))
    return np.c_[rad * np.cos(a), 0.7 * rad * np.sin(a)]


# --------------------------------------------------------------------------------------------
# Drawing helpers
# --------------------------------------------------------------------------------------------
def _shade(polys: np.ndarray, rgb: Sequence[float]) -> np.ndarray:
    """Lambert-shaded face colours for polygons ``(n, k, 3)`` (two-sided)."""
    e1 = polys[:, 1] - polys[:, 0]
    e2 = polys[:, 2] - polys[:, 0]
    nrm = np.cross(e1, e2)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
    lam = 0.35 + 0.65 * np.abs(nrm @ _LIGHT)
    return np.clip(np.asarray(rgb)[None, :] * lam[:, None], 0.0, 1.0)


def _box_quads(size=(0.9, 0.45, 0.18)) -> Tuple[np.ndarray, np.ndarray]:
    v, f = box_mesh(size)
    quads = np.array([[*f[k], f[k + 6][2]] for k in range(6)])
    return v, quads


def _posed_polys(motion: RigidMotion, t: np.ndarray, verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Faces of the body at each time: ``(len(t) · len(faces), k, 3)``."""
    w = motion.transform_points(np.asarray(t, dtype=float), verts)  # (m, nv, 3)
    return w[:, faces].reshape(-1, faces.shape[1], 3)


def _equal_axes(ax, pts: np.ndarray, pad: float = 0.3, zoom: float = 1.0) -> None:
    """Limits around ``pts`` with the same scale on every axis (box aspect = data ranges)."""
    lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    try:
        ax.set_box_aspect(tuple(hi - lo), zoom=zoom)
    except TypeError:  # matplotlib < 3.6: no zoom
        ax.set_box_aspect(tuple(hi - lo))


def _poly3d(polys: np.ndarray, colors: np.ndarray, alpha: float = 1.0, edge: str = "none", lw: float = 0.3):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    return Poly3DCollection(list(polys), facecolors=colors, edgecolors=edge, linewidths=lw, alpha=alpha)


def _rgba(colors: np.ndarray, alpha: float) -> np.ndarray:
    return np.c_[colors, np.full(len(colors), alpha)]


def _together(ax, parts, edge: str = "0.3", lw: float = 0.25) -> None:
    """One collection for several groups ``(polys, rgba)`` so that faces are depth-sorted together."""
    polys = np.concatenate([p for p, _ in parts])
    cols = np.concatenate([c for _, c in parts])
    ax.add_collection3d(_poly3d(polys, cols, edge=edge, lw=lw))


def _save(fig, path: Path, dpi: int = 110) -> Path:
    fig.savefig(path, dpi=dpi)
    return path


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------
def write_gif(path: PathLike, motion: RigidMotion, verts: np.ndarray, faces: np.ndarray, frames: int = 40,
              trail: int = 6, color: Sequence[float] = (0.85, 0.5, 0.15), view: Tuple[float, float] = (30, -60),
              size: float = 4.2) -> Path:
    """An animated GIF of the body ``(verts, faces)`` (body coordinates; faces may be polygons of
    any fixed size) moving along ``motion``: ``frames`` equally spaced times in real time, the
    last ``trail`` poses fading behind, the path dashed. matplotlib (Agg) draws, pillow writes."""
    from PIL import Image

    a, b = motion.domain
    path_pts = motion.position(np.linspace(a, b, 400))
    reach = np.abs(verts).max() if len(verts) else 0.0
    fig = figure((size, size))  # on its own Agg canvas: fig.canvas.buffer_rgba below
    ax = fig.add_subplot(projection="3d")
    fig.subplots_adjust(0, 0, 1, 1)
    ax.plot(*path_pts.T, color="0.6", lw=0.8, ls="--")
    _equal_axes(ax, path_pts, reach + 0.1, zoom=1.2)
    ax.view_init(elev=view[0], azim=view[1])
    ax.set_axis_off()
    nf = len(faces)
    coll = _poly3d(np.zeros((nf * trail, faces.shape[1], 3)), np.zeros((nf * trail, 3)), edge="k", lw=0.5)
    ax.add_collection3d(coll)
    fade = np.repeat(np.linspace(0.15, 1.0, trail), nf)
    images = []
    step = (b - a) / max(frames - 1, 1)
    for t in np.linspace(a, b, frames):
        ts = np.clip(t - 0.5 * step * np.arange(trail)[::-1], a, b)
        pol = _posed_polys(motion, ts, verts, faces)
        coll.set_verts(list(pol))
        coll.set_facecolor(np.c_[_shade(pol, color), fade])
        coll.set_edgecolor(np.c_[np.zeros((len(pol), 3)), fade])
        fig.canvas.draw()
        buf = np.asarray(fig.canvas.buffer_rgba())[..., :3]
        images.append(Image.fromarray(buf.copy()).quantize(colors=64))
    path = Path(path)
    images[0].save(path, save_all=True, append_images=images[1:], duration=max(20, int(1000 * step)), loop=0)
    return path


def figure7_boomerang(outdir: PathLike, gif_frames: int = 40) -> List[Path]:
    """Figure 7: ``fig7_boomerang.png`` (strip of posed frames, spin rate and turns) and
    ``fig7_boomerang.gif`` (the animation)."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    m = boomerang_motion()
    a, b = m.domain
    outline = _boomerang_outline()
    verts = np.c_[outline, np.zeros(len(outline))]
    face = np.arange(len(outline))[None, :]
    tt = np.linspace(a, b, 400)
    path = m.position(tt)

    fig = figure((11, 4.6))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ts = np.linspace(a, b, 21)
    polys = _posed_polys(m, ts, verts, face)
    ax.add_collection3d(_poly3d(polys, _shade(polys, (0.85, 0.5, 0.15)), edge="k", lw=0.4))
    ax.plot(*path.T, color="0.4", lw=0.8, ls="--")
    _equal_axes(ax, path, 0.4)
    ax.view_init(elev=55, azim=-80)
    ax.set_title("posed boomerang, 21 frames")
    ax2 = fig.add_subplot(1, 2, 2)
    w = np.linalg.norm(m.angular_velocity(tt), axis=1)
    ax2.plot(tt, w, color="C1", label="|Ω| (rad/s)")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("angular speed (rad/s)")
    ax2.set_ylim(0.0, 1.15 * w.max())
    # accumulated turns: ∫|Ω| dt / 2π, trapezoid rule on the sampled speed
    turns = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(tt))]) / (2 * np.pi)
    ax3 = ax2.twinx()
    ax3.plot(tt, turns, color="C0", label="turns")
    ax3.set_ylabel("accumulated turns")
    ax2.set_title(f"end rates 30 rad/s, {turns[-1]:.1f} turns in {b - a:g} s")
    fig.tight_layout()
    png = _save(fig, out / "fig7_boomerang.png")

    gif = write_gif(out / "fig7_boomerang.gif", m, verts, face, frames=gif_frames, view=(55, -80))
    return [png, gif]


def figure8_bspline_motion(outdir: PathLike) -> List[Path]:
    """Figure 8: ``fig8_bspline_motion.png`` — the motion of :func:`six_pose_motion`, six control
    poses (dark) and the body along the motion (light)."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    m, p, r = six_pose_motion()
    v, quads = _box_quads()
    a, b = m.domain
    fig = figure((8, 5.5))
    ax = fig.add_subplot(projection="3d")
    polys = _posed_polys(m, np.linspace(a, b, 22), v, quads)
    ctrl = np.einsum("nij,kj->nki", r.as_matrix(), v) + p[:, None, :]
    cpolys = ctrl[:, quads].reshape(-1, 4, 3)
    _together(ax, [(polys, _rgba(_shade(polys, (0.55, 0.75, 0.95)), 1.0)),
                   (cpolys, _rgba(_shade(cpolys, (0.12, 0.16, 0.4)), 0.6))])
    ax.plot(*p.T, color="k", lw=0.8, ls=":", label="control polygon")
    ax.plot(*m.position(np.linspace(a, b, 300)).T, color="C3", lw=1.2, label="position B-spline")
    _equal_axes(ax, p, 0.6)
    ax.view_init(elev=25, azim=-70)
    ax.legend(loc="upper left")
    ax.set_title("rigid motion by cubic B-splines in R³ and SO(3), six control poses (dark)")
    fig.tight_layout()
    return [_save(fig, out / "fig8_bspline_motion.png")]


def figure9_sweep(outdir: PathLike, samples: int = 90) -> List[Path]:
    """Figure 9: ``fig9_sweep.png`` — the :func:`cross_section` swept along the motion of Figure 8
    (closed tube with end caps) — and the mesh as ``fig9_sweep.glb``."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    m, p, _ = six_pose_motion()
    verts, faces = sweep(m, cross_section(), samples, caps=True)
    glb = write_glb(out / "fig9_sweep.glb", verts, faces, name="fig9_sweep")
    fig = figure((8, 5.5))
    ax = fig.add_subplot(projection="3d")
    tri = verts[faces]
    ax.add_collection3d(_poly3d(tri, _shade(tri, (0.9, 0.75, 0.45))))
    _equal_axes(ax, verts, 0.3)
    ax.view_init(elev=25, azim=-70)
    ax.set_title(f"sweep of a 2-D cross-section along the motion of Fig. 8 ({len(faces)} triangles)")
    fig.tight_layout()
    return [_save(fig, out / "fig9_sweep.png"), glb]


def figure10_interpolation(outdir: PathLike) -> List[Path]:
    """Figure 10: ``fig10_interpolation.png`` — :meth:`RigidMotion.interpolate` (cubic B-spline
    interpolation in R³ and SO(3), natural ends) through the six keyframe poses of
    :func:`six_keyframes` (keyframes dark, in-betweens light)."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    t, p, r = six_keyframes()
    m = RigidMotion.interpolate(t, p, r)
    v, quads = _box_quads()
    fig = figure((8, 5.5))
    ax = fig.add_subplot(projection="3d")
    inb = np.setdiff1d(np.round(np.linspace(t[0], t[-1], 26), 9), np.round(t, 9))
    polys = _posed_polys(m, inb, v, quads)
    keys = _posed_polys(m, t, v, quads)
    _together(ax, [(polys, _rgba(_shade(polys, (0.7, 0.85, 0.7)), 1.0)),
                   (keys, _rgba(_shade(keys, (0.08, 0.3, 0.12)), 1.0))])
    ax.plot(*m.position(np.linspace(t[0], t[-1], 300)).T, color="C3", lw=1.0)
    _equal_axes(ax, p, 0.6)
    ax.view_init(elev=25, azim=-65)
    ax.set_title("B-spline interpolation of six keyframe poses (dark) in R³ and SO(3)")
    fig.tight_layout()
    return [_save(fig, out / "fig10_interpolation.png")]


def write_all(outdir: PathLike) -> List[Path]:
    """Writes Figures 7–10 into ``outdir``; returns the paths."""
    paths: List[Path] = []
    for f in (figure7_boomerang, figure8_bspline_motion, figure9_sweep, figure10_interpolation):
        paths += f(outdir)
    return paths


# --------------------------------------------------------------------------------------------
# Report sections
# --------------------------------------------------------------------------------------------
@section("Figure 7: a boomerang — one Hermite position curve and one Hermite quaternion curve", order=60)
def figure7(ctx: Context) -> Section:
    files = figure7_boomerang(ctx.out, gif_frames=16 if ctx.quick else 40)
    m = boomerang_motion()
    a, b = m.domain
    t = np.linspace(a, b, 4001)
    speed = np.linalg.norm(m.angular_velocity(t), axis=1)
    turns = float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)) / (2 * np.pi))
    k = m.kinematics([a, b], order=1)
    rows = [["start", *k.velocity[0], *k.omega[0]], ["end", *k.velocity[1], *k.omega[1]]]
    header = ["end", "vx", "vy", "vz", "Ωx (rad/s)", "Ωy", "Ωz"]
    csv = ctx.write_csv("fig7_boomerang_ends.csv", header, rows)
    html = (
        "<p>Translation: one cubic Hermite curve in R³ that leaves the origin and comes back; rotation: one Hermite "
        "quaternion curve (§5.2) with body angular velocity 30 rad/s about the boomerang's normal at both ends. "
        f"The large end rates (and whole turns along the middle increment) make it spin {turns:.1f} revolutions in "
        f"{b - a:g} s at 30–{speed.max():.1f} rad/s. Measured end rates (the requested ones are met exactly):</p>"
        + html_table(header, rows, csv)
        + _img("fig7_boomerang.png", "Posed boomerang along the motion (21 frames) and its spin rate / turns.")
        + _img("fig7_boomerang.gif", "The animation (GIF, real time).")
    )
    return Section(html, [f.name for f in files] + [csv])


@section("Figure 8: rigid motion by cubic B-splines with six control poses", order=61)
def figure8(ctx: Context) -> Section:
    files = figure8_bspline_motion(ctx.out)
    html = (
        "<p>Six control poses (dark): uniform cubic B-splines in R³ (position) and SO(3) (the cumulative "
        "B-spline quaternion curve), both with reflected phantom ends so the motion starts at the first pose and "
        "ends at the last.</p>"
        + _img("fig8_bspline_motion.png", "Rigid motion by a cubic B-spline quaternion curve.")
    )
    return Section(html, [f.name for f in files])


@section("Figure 9: sweeping a 2-D cross-section along the motion of Figure 8", order=62)
def figure9(ctx: Context) -> Section:
    files = figure9_sweep(ctx.out, samples=50 if ctx.quick else 90)
    html = (
        "<p>The cross-section lies in the body x–y plane and is carried by the motion of Figure 8; the mesh "
        "(<code>quatcurve.sweep</code>, end caps on) is closed and consistently oriented, and is also written as "
        "glTF 2.0 binary for any 3-D viewer.</p>"
        + _img("fig9_sweep.png", "Sweep object generated from the motion of Figure 8.")
    )
    return Section(html, [f.name for f in files])


@section("Figure 10: B-spline interpolation of six keyframe poses", order=63)
def figure10(ctx: Context) -> Section:
    files = figure10_interpolation(ctx.out)
    t, p, r = six_keyframes()
    m = RigidMotion.interpolate(t, p, r)
    pos, rot = m.pose(t)
    perr = float(np.abs(pos - p).max())
    rerr = float((rot.inv() * r).magnitude().max())
    html = (
        "<p>Position and orientation are the interpolating cubic B-splines in R³ and SO(3) "
        "(<code>RigidMotion.interpolate</code>: natural ends, knots at the keyframe times); the six keyframes are "
        f"drawn dark. Largest keyframe errors: position {perr:.1e}, orientation {rerr:.1e} rad.</p>"
        + _img("fig10_interpolation.png", "B-spline quaternion interpolation of six keyframe poses.")
    )
    return Section(html, [f.name for f in files])
