"""Figures 2–6 of the paper, drawn from the library's own basis and curve code."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import _native
from quatcurve.plot import draw_sphere, sphere_points

from . import Context, Section, html_table, section
from ._common import figure


def _img(name: str, caption: str) -> str:
    return f'<figure><img src="{name}" alt="{caption}"><figcaption>{caption}</figcaption></figure>'


def _basis_figure(ctx: Context, name: str, t: np.ndarray, values: np.ndarray, first: int, label: str,
                  column: str, title: str, caption: str, figsize=(6, 3.4)) -> Section:
    """Plots columns ``first..`` of ``values`` over ``t`` (legend ``label.format(i)``) into
    ``name``.png and writes all columns to ``name``.csv."""
    fig = figure(figsize)
    ax = fig.subplots()
    for i in range(first, values.shape[1]):
        ax.plot(t, values[:, i], label=label.format(i))
    ax.set_xlabel("t")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=4)
    fig.tight_layout()
    fig.savefig(ctx.path(f"{name}.png"), dpi=110)
    header = ["t"] + [f"{column}_{i}" for i in range(values.shape[1])]
    csv = ctx.write_csv(f"{name}.csv", header, np.column_stack([t, values]).tolist())
    return Section(_img(f"{name}.png", caption), [f"{name}.png", csv])


@section("Figure 2: cumulative Bernstein basis β̃ᵢ (cubic)", order=10)
def figure2(ctx: Context) -> Section:
    t = np.linspace(0.0, 1.0, 201)
    b = _native.bernstein_basis_values(3, 0.0, 1.0, t)
    return _basis_figure(ctx, "fig2_bernstein_cumulative", t, b, 0, "β̃$_{{{},3}}$", "beta_tilde",
                         "Cumulative cubic Bernstein basis",
                         "β̃ᵢ,₃(t) = Σⱼ≥ᵢ C(3,j)(1−t)³⁻ʲtʲ from quatcurve's BernsteinBasis; β̃₀ = 1.", figsize=(5, 3.4))


def _bspline_setup():
    n_ctrl, k = 8, 4
    knots = np.arange(n_ctrl + k, dtype=float)
    t = np.linspace(knots[k - 1], knots[n_ctrl], 401)
    cum = _native.bspline_basis_values(k, knots, n_ctrl, t)
    plain = cum - np.column_stack([cum[:, 1:], np.zeros(len(t))])
    return t, cum, plain


@section("Figure 4: B-spline basis functions B_{i,4}", order=11)
def figure4(ctx: Context) -> Section:
    t, _, plain = _bspline_setup()
    unity = np.max(np.abs(plain.sum(axis=1) - 1))
    return _basis_figure(ctx, "fig4_bspline_basis", t, plain, 0, "B$_{{{},4}}$", "B",
                         "Uniform cubic B-spline basis (domain [t₃, t₈])",
                         "B_{i,4} = B̃_{i,4} − B̃_{i+1,4}, from quatcurve's KnotBasis (knots 0, 1, …, 11; 8 controls). "
                         f"Partition of unity: max |Σ B − 1| = {unity:.1e}.")


@section("Figure 5: cumulative B-spline basis B̃_{i,4}", order=12)
def figure5(ctx: Context) -> Section:
    t, cum, _ = _bspline_setup()
    return _basis_figure(ctx, "fig5_bspline_cumulative", t, cum, 1, "B̃$_{{{},4}}$", "B_tilde",
                         "Cumulative cubic B-spline basis",
                         "B̃_{i,4} = Σ_{j≥i} B_{j,4} from quatcurve's KnotBasis: each rises from 0 to 1 "
                         "over [t_i, t_{i+3}] (non-constant on 3 spans, B_{i,4} on 4).")


@section("Figure 3: Hermite quaternion curves with different ω_b", order=13)
def figure3(ctx: Context) -> Section:
    qa = Rotation.identity()
    qb = Rotation.from_rotvec([0.0, 0.0, 1.6])
    wa = np.array([0.0, 2.5, 0.0])
    wbs = [np.array(v) for v in ([0.0, 2.5, 0.0], [2.5, 0.0, 0.0], [0.0, 0.0, 6.0], [-4.0, -2.0, 0.0], [0.0, -6.0, 3.0])]
    fig = figure((6, 6))
    ax = fig.add_subplot(projection="3d")
    draw_sphere(ax)
    t = np.linspace(0.0, 1.0, 300)
    rows = []
    for wb in wbs:
        c = qc.Hermite(qa, qb, wa, wb)
        p = sphere_points(c.as_quat(t))
        label = "(" + ", ".join(f"{v:g}" for v in wb) + ")"
        ax.plot(p[:, 0], p[:, 1], p[:, 2], label=f"ω_b = {label} rad/s")
        end = c.angular_velocity([0.0, 1.0])
        rows.append([label, float(np.linalg.norm(end[0] - wa)), float(np.linalg.norm(end[1] - wb))])
    e = sphere_points(np.vstack([qa.as_quat(), qb.as_quat()]))
    ax.scatter(e[:, 0], e[:, 1], e[:, 2], color="k", s=30)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("Hermite curves q_a → q_b, ω_a fixed (image of the body x axis)")
    fig.tight_layout()
    fig.savefig(ctx.path("fig3_hermite.png"), dpi=110)
    header = ["omega_b (rad/s)", "|Ω(0) − ω_a|", "|Ω(1) − ω_b|"]
    csv = ctx.write_csv("fig3_hermite_end_rates.csv", header, rows)
    return Section(
        _img("fig3_hermite.png", "Same end rotations q_a = I, q_b = 1.6 rad about z and ω_a = (0, 2.5, 0) rad/s; "
             "different ω_b. Curves are projected on the unit sphere as the image R(q(t))·x̂ of the body x axis.")
        + "<p>End angular velocities are met exactly:</p>" + html_table(header, rows, csv),
        ["fig3_hermite.png", csv],
    )


@section("Figure 6: B-spline with six control rotations, local control", order=14)
def figure6(ctx: Context) -> Section:
    rv = np.array([[0.0, 0.0, 0.0], [0.0, 0.9, 0.3], [0.6, 1.2, 0.9], [1.3, 0.6, 1.5], [1.2, -0.4, 1.9], [0.5, -0.9, 2.4]])
    ctrl = Rotation.from_rotvec(rv)
    moved = rv.copy()
    l = 3
    moved[l] = moved[l] + np.array([0.5, 0.7, -0.6])
    ctrl2 = Rotation.from_rotvec(moved)
    c1, c2 = qc.BSpline(ctrl), qc.BSpline(ctrl2)
    t = np.linspace(*c1.domain, 1001)
    q1, q2 = c1.as_quat(t), c2.as_quat(t)
    diff = np.linalg.norm(q1 - q2, axis=1)
    changed = diff > 0
    # the knots of the uniform default are t_i = i − 2: control l influences [t_l, t_{l+4}] = [l−2, l+2]
    lo, hi = l - 2.0, l + 2.0
    outside = (t < lo) | (t > hi)
    axis = np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0])
    fig = figure((6, 6))
    ax = fig.add_subplot(projection="3d")
    draw_sphere(ax)
    p1, p2 = sphere_points(q1, axis), sphere_points(q2, axis)
    ax.plot(p1[:, 0], p1[:, 1], p1[:, 2], "b-", label="original")
    seg = np.where(changed, 1.0, np.nan)[:, None]
    ax.plot(*(p2 * seg).T, "r--", label=f"control {l} moved (changed part)")
    for cs, m, col in ((ctrl, "o", "b"), (ctrl2, "^", "r")):
        pc = cs.apply(axis)
        ax.scatter(pc[:, 0], pc[:, 1], pc[:, 2], marker=m, color=col, s=25)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title("Cubic B-spline quaternion curve, six control rotations")
    fig.tight_layout()
    fig.savefig(ctx.path("fig6_bspline_local.png"), dpi=110)
    rows = [[float(lo), float(hi), float(t[changed].min()), float(t[changed].max()), float(diff[outside].max())]]
    header = ["support start", "support end", "first changed t", "last changed t", "max |Δq| outside support"]
    csv = ctx.write_csv("fig6_local_control.csv", header, rows)
    return Section(
        _img("fig6_bspline_local.png", f"Moving control rotation q_{l} changes the curve only on [t_{l}, t_{l + 4}] = [{lo:g}, {hi:g}] "
             "(dashed); elsewhere it is bit-identical. Projection: image of a fixed body axis.")
        + html_table(header, rows, csv),
        ["fig6_bspline_local.png", csv],
    )
