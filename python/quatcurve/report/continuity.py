"""Accuracy of the measurements, continuity at the joints, and a multi-revolution Hermite curve."""

from __future__ import annotations

from math import comb

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc
from quatcurve import baselines as qb
from quatcurve import dynamics
from quatcurve.plot import draw_sphere, sphere_points

from . import Context, Section, html_table, section
from ._common import OURS_SPLINE_NOTE, figure, ours_spline, random_polygon

#: a joint counts as continuous in a quantity when its jump is below this, relative to 1 + scale
CONTINUITY_TOL = 1e-6


def continuity_rows(seed: int = 7, n: int = 8, step: float = 1.0):
    """One row per curve through the same keyframes: max jump of Ω and Ω̇ at the joints,
    relative to 1 + the quantity's size there, and the verdict (C0/C1/C2)."""
    times = np.arange(n, dtype=float)
    keys = random_polygon(np.random.default_rng(seed), n, step)
    curves = {
        "ours: C² cubic B-spline through keyframes": ours_spline(times, keys),
        "ours: uniform cubic B-spline (keyframes as controls)": qc.BSpline(keys),
        "ours: piecewise slerp": qc.PiecewiseSlerp(times, keys),
        "ours: Hermite spline (Catmull-Rom-like rates)": qc.HermiteSpline(times, keys),
        "Shoemake spline (slerp de Casteljau)": qb.ShoemakeSpline(times, keys),
        "squad": qb.Squad(times, keys),
        "Schlag B-spline (slerp de Boor)": qb.SchlagBSpline(keys, interpolate=True),
    }
    rows = []
    for name, c in curves.items():
        j = dynamics.joint_jumps(c, at=times[1:-1])  # every curve here joins at the keyframes
        rows.append(_row(name, j[:, 1], j[:, 2], j[:, 3], j[:, 4]))
    j = dynamics.joint_jumps(RotationSpline(times, keys))  # its joints are its times (no Ω̈: one-sided differences)
    rows.append(_row("scipy RotationSpline", j[:, 1], j[:, 2], j[:, 3], j[:, 4]))
    return rows


def _row(name, dw, da, sw, sa):
    rw = float(np.max(dw / (1 + sw)))
    ra = float(np.max(da / (1 + sa)))
    verdict = "C2" if max(rw, ra) < CONTINUITY_TOL else ("C1" if rw < CONTINUITY_TOL else "C0")
    return [name, float(np.max(dw)), rw, float(np.max(da)), ra, verdict]


@section("Continuity at the joints", order=40)
def continuity(ctx: Context) -> Section:
    rows = continuity_rows(seed=ctx.seed + 7)
    header = ["curve", "max |ΔΩ| (rad/s)", "relative", "max |ΔΩ̇| (rad/s²)", "relative", "verdict"]
    csv = ctx.write_csv("continuity.csv", header, rows)
    html = (
        "<p>Eight keyframes 1 rad apart (random axes) at t = 0..7; the jump of body angular velocity Ω and of angular "
        "acceleration Ω̇ across each interior keyframe/knot, from one-sided values 10⁻⁶ of a span inside each side "
        f"corrected to first order. “Relative” divides by 1 + the size of the quantity there; verdict C2 when both "
        f"relative jumps are below {CONTINUITY_TOL:g}, C1 when only Ω's is. {OURS_SPLINE_NOTE}</p>"
        + html_table(header, rows, csv)
        + "<p>The paper: our curves are C² (no torque jump at the joints), “the piecewise cubic quaternion curves (based "
        "on the de Casteljau type construction) … have torque jump at each curve joint”.</p>"
    )
    return Section(html, [csv])


@section("A multi-revolution Hermite curve", order=45)
def multi_revolution(ctx: Context) -> Section:
    qa = Rotation.identity()
    qb_ = Rotation.from_rotvec([0.0, 0.9, 0.0])
    wa = np.array([0.0, 0.0, 25.0])
    wb = np.array([20.0, 0.0, 0.0])
    revs = 2
    ours = qc.Hermite(qa, qb_, wa, wb, revolutions=revs)
    # the slerp construction sees only the four control rotations (each log bounded by π)
    q1 = qa * Rotation.from_rotvec(wa / 3.0)
    q2 = qb_ * Rotation.from_rotvec(-wb / 3.0)
    ctrl = Rotation.concatenate([qa, q1, q2, qb_])
    slerp = qb.SlerpBezier(ctrl)
    same_ctrl = qc.Bezier(ctrl)
    t = np.linspace(0.0, 1.0, 2001)
    rows = []
    for name, c in (("ours: Hermite, 2 extra revolutions", ours), ("ours: Bézier on the 4 control rotations (short logs)", same_ctrl),
                    ("Shoemake slerp Bézier on the same 4 control rotations", slerp)):
        w = c.angular_velocity(t)
        speed = np.linalg.norm(w, axis=1)
        travelled = float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)))
        end = c.angular_velocity([0.0, 1.0])
        rows.append([name, travelled, travelled / (2 * np.pi), float(np.linalg.norm(end[0] - wa)), float(np.linalg.norm(end[1] - wb)),
                     float(dynamics.acceleration_energy(c))])
    fig = figure((10, 4.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    draw_sphere(ax)
    for c, style, lab in ((ours, "b-", "ours (Hermite, 2 revs)"), (slerp, "r--", "slerp Bézier, same controls")):
        p = sphere_points(c.as_quat(t), (0.0, 1.0, 0.0))
        ax.plot(p[:, 0], p[:, 1], p[:, 2], style, lw=0.9, label=lab)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("image of the body y axis")
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.plot(t, np.linalg.norm(ours.angular_velocity(t), axis=1), "b-", label="ours |Ω|")
    ax2.plot(t, np.linalg.norm(slerp.angular_velocity(t), axis=1), "r--", label="slerp Bézier |Ω|")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("rad/s")
    ax2.legend()
    fig.tight_layout()
    fig.savefig(ctx.path("multi_revolution_hermite.png"), dpi=110)
    header = ["curve", "∫|Ω|dt (rad)", "turns", "|Ω(0) − ω_a|", "|Ω(1) − ω_b|", "∫|Ω̇|²dt"]
    csv = ctx.write_csv("multi_revolution.csv", header, rows)
    html = (
        f"<p>A Hermite curve from q_a = I to q_b = 0.9 rad about y with ω_a = {_v(wa)} rad/s, ω_b = {_v(wb)} rad/s and "
        f"{revs} extra revolutions over one second. Its increments ω_i are arbitrary vectors, so the curve turns as many times "
        "as asked and meets both end angular velocities exactly. A slerp-based curve only sees control rotations, "
        "and every slerp takes log(a⁻¹b) of norm ≤ π: on the same four control rotations Shoemake's Bézier (and even our "
        "Bézier built from the rotations, which re-takes the short logs) lose the winding and miss the end velocities.</p>"
        '<img src="multi_revolution_hermite.png" alt="multi-revolution Hermite">'
        + html_table(header, rows, csv)
    )
    return Section(html, ["multi_revolution_hermite.png", csv])


def _v(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


@section("Accuracy of the measurements", order=20)
def accuracy(ctx: Context) -> Section:
    """The energies of the torque experiment against closed forms (one-axis polynomial rotations)."""
    rows = []
    for n, a, T in ((3, [0.0, 0.7, -0.4, 2.0], 1.0), (5, [0.1, 1.0, 3.0, 2.0, 4.5, 9.0], 2.5)):
        a = np.asarray(a)
        c = qc.Bezier(Rotation.from_rotvec(np.outer(a, [0.0, 0.0, 1.0])), times=(0.0, T), keep_signs=True)
        # θ(u) = Σ a_i B_{i,n}(u) about z; θ_uu in the Bernstein basis of degree n − 2
        d2 = n * (n - 1) * (a[2:] - 2 * a[1:-1] + a[:-2])
        # ∫_0^1 θ_uu² du exactly: Gram matrix of Bernstein polynomials of degree m
        m = n - 2
        gram = np.array([[comb(m, i) * comb(m, j) / (comb(2 * m, i + j) * (2 * m + 1)) for j in range(m + 1)] for i in range(m + 1)])
        exact = float(d2 @ gram @ d2) / T**3
        got, err, evals = dynamics.acceleration_energy(c, full=True)
        rows.append([f"Bézier degree {n} about z over [0, {T:g}]", exact, got, abs(got - exact) / exact, evals])
    header = ["curve", "closed form ∫|Ω̇|²dt", "quatcurve.dynamics", "relative error", "evaluations"]
    csv = ctx.write_csv("accuracy.csv", header, rows)
    html = (
        "<p>Energies are integrated by adaptive Gauss–Legendre quadrature on each piece between break points "
        "(relative tolerance 1e-11 per piece); derivatives of our curves come from the engine's recursion, those of the "
        "slerp baselines from order-3 Taylor arithmetic through the slerp recursion (exact to rounding, no finite "
        "differences). A check against closed forms:</p>" + html_table(header, rows, csv)
    )
    return Section(html, [csv])
