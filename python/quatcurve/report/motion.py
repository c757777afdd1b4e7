"""Figures 7–10 of the paper (§6.2, rigid motions), drawn by :mod:`quatcurve.report_motion`."""

from __future__ import annotations

import numpy as np

from quatcurve import RigidMotion
from quatcurve import report_motion as rm

from . import Context, Section, html_table, section
from .figures import _img


@section("Figure 7: a boomerang — one Hermite position curve and one Hermite quaternion curve", order=60)
def figure7(ctx: Context) -> Section:
    files = rm.figure7_boomerang(ctx.out, gif_frames=16 if ctx.quick else 40)
    m = rm.boomerang_motion()
    a, b = m.domain
    t = np.linspace(a, b, 4001)
    speed = np.linalg.norm(m.angular_velocity(t), axis=1)
    turns = float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)) / (2 * np.pi))
    k = m.kinematics([a, b], order=1)
    rows = [["start", *k["velocity"][0], *k["angular_velocity"][0]], ["end", *k["velocity"][1], *k["angular_velocity"][1]]]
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
    files = rm.figure8_bspline_motion(ctx.out)
    html = (
        "<p>Six control poses (dark): uniform cubic B-splines in R³ (position) and SO(3) (the cumulative "
        "B-spline quaternion curve), both with reflected phantom ends so the motion starts at the first pose and "
        "ends at the last.</p>"
        + _img("fig8_bspline_motion.png", "Rigid motion by a cubic B-spline quaternion curve.")
    )
    return Section(html, [f.name for f in files])


@section("Figure 9: sweeping a 2-D cross-section along the motion of Figure 8", order=62)
def figure9(ctx: Context) -> Section:
    files = rm.figure9_sweep(ctx.out, samples=50 if ctx.quick else 90)
    html = (
        "<p>The cross-section lies in the body x–y plane and is carried by the motion of Figure 8; the mesh "
        "(<code>quatcurve.sweep</code>, end caps on) is closed and consistently oriented, and is also written as "
        "glTF 2.0 binary for any 3-D viewer.</p>"
        + _img("fig9_sweep.png", "Sweep object generated from the motion of Figure 8.")
    )
    return Section(html, [f.name for f in files])


@section("Figure 10: B-spline interpolation of six keyframe poses", order=63)
def figure10(ctx: Context) -> Section:
    files = rm.figure10_interpolation(ctx.out)
    t, p, r = rm.six_keyframes()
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
