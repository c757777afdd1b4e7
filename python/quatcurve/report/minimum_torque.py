"""Minimum-torque curves: the paper's open problem (its §7 asks for orientation curves of least
torque), answered by :meth:`quatcurve.BSpline.minimum_energy`.

Three parts:

1. *The §6.1 keyframes* (those of :mod:`.torque`'s spline experiment, the first
   ``MAX_TRIALS`` trials per step size): the minimum-acceleration and minimum-torque B-splines
   against ``BSpline.interpolate``, Shoemake's spline, squad and scipy's ``RotationSpline``, by
   ``∫|Ω̇|² dt``, ``∫|τ|² dt``, peak ``|τ|`` and the largest jump of ``Ω`` and ``Ω̇`` at a joint.
2. *Refinement*: the energies on one trial as ``knots_per_interval`` grows (nested spaces, so
   non-increasing; the limit is the Riemannian cubic of Noakes, Heinzinger & Paden 1989).
3. *A slew* (:mod:`._slew`): a spacecraft inertia with products of inertia, two attitudes with
   given end body rates, and the same with two waypoints; the table and ``|τ(t)|``.
"""

from __future__ import annotations

from typing import Any, Dict, List

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc
from quatcurve import baselines as qb
from quatcurve import dynamics

from . import Context, Section, html_table, section
from ._common import figure
from ._slew import SLEW_METHODS, Slew, slew_curves, slew_rows
from .torque import INERTIA, N_KEYS, QUICK_STEPS, STEPS, keyframe_trials

#: trials per step size of part 1 (scipy's spline is measured through Python calls, ~0.3 s per trial: this keeps the section at a few seconds)
MAX_TRIALS = 5
#: the curves of part 1, in table order
METHODS = ("min-acceleration", "min-torque", "interpolate", "Shoemake", "squad", "scipy")
#: ``knots_per_interval`` of the refinement table
REFINEMENT = (1, 2, 4, 8, 16)
#: a spacecraft-like body inertia (kg·m²) with products of inertia, for the slew
SPACECRAFT_INERTIA = np.array([[4.5, -0.3, 0.1], [-0.3, 6.2, 0.25], [0.1, 0.25, 3.8]])
TRIAL_MEASURES = ("E_alpha", "E_tau", "peak_tau", "jump_omega", "jump_alpha")


def _curve(method: str, times: np.ndarray, keys: Rotation) -> Any:
    if method == "min-acceleration":
        return qc.BSpline.minimum_energy(times, keys)
    if method == "min-torque":
        return qc.BSpline.minimum_energy(times, keys, "torque", INERTIA)
    if method == "interpolate":
        return qc.BSpline.interpolate(times, keys)
    if method == "Shoemake":
        return qb.ShoemakeSpline(times, keys)
    if method == "squad":
        return qb.Squad(times, keys)
    return RotationSpline(times, keys)


def keyframe_rows(ctx: Context, steps: Dict[str, float]) -> List[List[object]]:
    """Per trial and method: step name, step, seed, method, then ``TRIAL_MEASURES`` (NaN where
    the curve could not be built)."""
    rows = []
    times = np.arange(N_KEYS, dtype=float)
    for name, step, seed, keys in keyframe_trials(ctx, steps, MAX_TRIALS):
        for m in METHODS:
            try:
                c = _curve(m, times, keys)
                j = dynamics.joint_jumps(c)  # scipy's spline too (one-sided differences, no Ω̈)
                c = dynamics.from_callable(c) if m == "scipy" else c   # wrapped once for the three measures
                vals = [dynamics.acceleration_energy(c), dynamics.torque_energy(c, INERTIA), dynamics.peak_torque(c, INERTIA)[0],
                        float(j[:, 1].max()), float(j[:, 2].max())]
            except ValueError:
                vals = [float("nan")] * len(TRIAL_MEASURES)
            rows.append([name, step, seed, m] + vals)
    return rows


def _keyframe_summary(rows: List[List[object]], steps: Dict[str, float]) -> List[List[object]]:
    """Per step size and method: trials, median ratios to the optimum of each energy (and to
    the minimum-torque curve's peak), the largest jumps, and the fraction of trials where the
    method is not below the optimum."""
    out = []
    for name, step in steps.items():
        by = {m: {r[2]: r[4:] for r in rows if r[0] == name and r[3] == m} for m in METHODS}
        for m in METHODS:
            seeds = [s for s in by[m] if np.all(np.isfinite(by[m][s])) and s in by["min-acceleration"] and s in by["min-torque"]]
            if not seeds:
                out.append([name, step, m, 0] + [float("nan")] * 6)
                continue
            v = np.array([by[m][s] for s in seeds])
            acc = np.array([by["min-acceleration"][s][0] for s in seeds])
            tor = np.array([by["min-torque"][s][1] for s in seeds])
            peak = np.array([by["min-torque"][s][2] for s in seeds])
            out.append([name, step, m, len(seeds), float(np.median(v[:, 0] / acc)), float(np.median(v[:, 1] / tor)),
                        float(np.median(v[:, 2] / peak)), float(v[:, 3].max()), float(v[:, 4].max()),
                        float(np.mean((v[:, 0] >= acc) & (v[:, 1] >= tor)))])
    return out


def refinement_rows(keys: Rotation) -> List[List[object]]:
    """Per ``knots_per_interval``: ``∫|Ω̇|²`` of the acceleration optimum, its SQP iterations,
    ``∫|τ|²`` of the torque optimum, its iterations (energies by the adaptive integral of
    :mod:`quatcurve.dynamics`); first row ``BSpline.interpolate`` (kpi "—")."""
    times = np.arange(len(keys), dtype=float)
    ref = qc.BSpline.interpolate(times, keys)
    rows: List[List[object]] = [["interpolate", dynamics.acceleration_energy(ref), "", dynamics.torque_energy(ref, INERTIA), ""]]
    for k in REFINEMENT:
        a, ra = qc.BSpline.minimum_energy(times, keys, knots_per_interval=k, return_info=True)
        t, rt = qc.BSpline.minimum_energy(times, keys, "torque", INERTIA, knots_per_interval=k, return_info=True)
        rows.append([k, dynamics.acceleration_energy(a), ra.iterations, dynamics.torque_energy(t, INERTIA), rt.iterations])
    return rows


def spacecraft_slews() -> Dict[str, Slew]:
    """The report's slews: 150° about (1, 2, 2)/3 in 30 s from and to given body rates, and
    the same with two waypoints (at 11 s and 19 s) off the direct path."""
    q0 = Rotation.identity()
    q1 = Rotation.from_rotvec(np.radians(150.0) * np.array([1.0, 2.0, 2.0]) / 3.0)
    w0, w1 = np.array([0.05, -0.02, 0.03]), np.array([0.0, 0.03, -0.04])
    wp = Rotation.from_rotvec([[0.5, 0.1, 0.9], [0.4, 1.6, 1.3]])
    return {
        "direct": Slew(np.array([0.0, 30.0]), Rotation.concatenate([q0, q1]), w0, w1, SPACECRAFT_INERTIA),
        "two waypoints": Slew(np.array([0.0, 11.0, 19.0, 30.0]), Rotation.concatenate([q0, wp, q1]), w0, w1, SPACECRAFT_INERTIA),
    }


#: a long slew with fast end rates where the start from interpolate's curve reaches only a poor local
#: optimum and the second start (the clamped cumulative Hermite) the good one: inertia diag(1, 2, 3)
LONG_SLEW = Slew(np.array([0.0, 18.0]), Rotation.from_rotvec([[-1.05, 0.93, 1.8], [2.37, -0.75, -0.89]]),
                 np.array([0.27, -0.33, 0.15]), np.array([-0.37, -0.25, 0.08]), np.diag([1.0, 2.0, 3.0]))


def _turned(curve: Any, s: Slew, samples: int = 2001) -> float:
    """``∫|Ω| dt`` (rad) over the slew, by the trapezoid rule on ``samples`` times."""
    t = np.linspace(s.times[0], s.times[-1], samples)
    w = np.linalg.norm(curve(t, 1), axis=1)
    return float(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t)))


def _slew_claim(label: str, rows: List[List[object]], best: str, ratio: Dict[str, float]) -> str:
    """One sentence per slew from its table rows (name, ∫|τ|², peak, ∫|Ω̇|², |ΔΩ|, |ΔΩ̇|, ...)."""
    others = ", ".join(f"{m} ×{ratio[m]:.3f}" for m in SLEW_METHODS if m != "min-torque")
    peak = min(rows, key=lambda r: r[3])
    jumps = [r[1] for r in rows if r[5] > 1e-6]
    out = f"<li>{label}: least ∫|τ|² by <b>{best}</b>; ∫|τ|² of the others relative to the minimum-torque curve: {others}. "
    out += f"Lowest peak |τ|: {peak[1]} ({peak[3]:.3g} N·m)" + ("." if peak[1] == "min-torque" else "; the optimum minimises ∫|τ|², not the peak.")
    steps = [r[1] for r in rows if r[5] <= 1e-6 and r[6] > 1e-6]
    if steps:
        out += f" Ω̇ jumps at the waypoints for {', '.join(steps)} (C¹): a step in the torque."
    if jumps:
        out += (f" The body rate jumps at the waypoints for {', '.join(jumps)} (uneven leg times: these are C¹ only at "
                "uniform times), an impulsive torque that ∫|τ|² leaves out.")
    return out + "</li>"


def _slew_figure(ctx: Context, slews: Dict[str, Slew], name: str) -> None:
    fig = figure((5.5 * len(slews), 3.6))
    axes = fig.subplots(1, len(slews))
    for ax, (label, s) in zip(np.atleast_1d(axes), slews.items()):
        t = np.linspace(s.times[0], s.times[-1], 601)
        for m, c in slew_curves(s).items():
            ax.plot(t, np.linalg.norm(dynamics.torque(c, t, s.inertia), axis=1), label=m, lw=1.8 if m == "min-torque" else 1.0)
        for tk in s.times[1:-1]:
            ax.axvline(tk, color="k", lw=0.5, ls=":")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("|τ| (N·m)")
        ax.set_title(f"slew: {label}", fontsize=10)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(ctx.path(name), dpi=110)


@section("Minimum-torque curves (the paper's open problem)", order=35)
def minimum_torque(ctx: Context) -> Section:
    steps = QUICK_STEPS if ctx.quick else STEPS
    # 1. the §6.1 keyframes
    rows = keyframe_rows(ctx, steps)
    raw = ctx.write_csv("minimum_torque_trials.csv", ["step", "step_rad", "seed", "method", *TRIAL_MEASURES], rows)
    summary = _keyframe_summary(rows, steps)
    sh = ["step", "step (rad)", "method", "trials", "∫|Ω̇|² ÷ min-acceleration's (median)", "∫|τ|² ÷ min-torque's (median)",
          "peak |τ| ÷ min-torque's (median)", "largest |ΔΩ| at a joint (rad/s)", "largest |ΔΩ̇| at a joint (rad/s²)",
          "fraction of trials not below either optimum"]
    scsv = ctx.write_csv("minimum_torque_summary.csv", sh, summary)
    failed = sorted({f"{r[3]} (seed {r[2]})" for r in rows if not np.isfinite(r[4])})
    # 2. refinement on the first trial of the middle step size
    name, step = list(steps.items())[len(steps) // 2]
    _, _, seed, keys = next(k for k in keyframe_trials(ctx, steps, 1) if k[0] == name)
    ref = refinement_rows(keys)
    rh = ["knots_per_interval", "∫|Ω̇|² of min-acceleration (rad²/s³)", "its iterations", "∫|τ|² of min-torque ((N·m)²·s)", "its iterations"]
    rcsv = ctx.write_csv("minimum_torque_refinement.csv", rh, ref)
    finest = ref[-1]
    drop = [(r[1] - finest[1]) / finest[1] for r in ref[1:-1]]
    # 3. the slews
    slews = {**spacecraft_slews(), "long slew with fast ends": LONG_SLEW}
    th = ["slew", "method", "∫|τ|² ((N·m)²·s)", "peak |τ| (N·m)", "∫|Ω̇|² (rad²/s³)", "largest |ΔΩ| at a joint (rad/s)",
          "largest |ΔΩ̇| at a joint (rad/s²)", "end-rate miss (rad/s)", "attitude miss (rad)"]
    srows = [[label, *r] for label, s in slews.items() for r in slew_rows(s)]
    tcsv = ctx.write_csv("minimum_torque_slew.csv", th, srows)
    _slew_figure(ctx, slews, "minimum_torque_slew.png")
    best = {label: min((r for r in srows if r[0] == label), key=lambda r: r[2])[1] for label in slews}
    worst_miss = max(max(r[7], r[8]) for r in srows)
    ratios = {label: {r[1]: r[2] / next(x for x in srows if x[0] == label and x[1] == "min-torque")[2] for r in srows if r[0] == label}
              for label in slews}
    lines = "".join(_slew_claim(label, [r for r in srows if r[0] == label], best[label], ratios[label]) for label in slews)
    s0 = slews["direct"]
    turned = {m: _turned(c, LONG_SLEW) for m, c in slew_curves(LONG_SLEW).items()}
    html = (
        "<p>The paper ends by asking for orientation curves that minimise torque. "
        "<code>qc.BSpline.minimum_energy(times, keys, energy=\"acceleration\"|\"torque\", inertia=I)</code> "
        "gives the cubic B-spline through every keyframe (error ≤ 1e-10 rad) of least ∫|Ω̇|²dt or ∫|τ|²dt "
        "(τ = IΩ̇ + Ω × IΩ, body frame), over the spline space with <code>knots_per_interval</code> = 4 equal knot spans "
        "between keyframes, natural ends unless rates are given; solved by equality-constrained Gauss–Newton on banded systems.</p>"
        f"<h3>On the §6.1 keyframes</h3><p>The keyframes of the spline experiment above ({N_KEYS} at t = 0…{N_KEYS - 1}, "
        f"the first {min(MAX_TRIALS, ctx.trials)} trials per step size), inertia diag(1, 2, 3) kg·m². Ratios are per trial to the "
        "minimum-acceleration curve's ∫|Ω̇|² and to the minimum-torque curve's ∫|τ|² and peak |τ| (above 1: more than the optimum). "
        "Energies by adaptive Gauss–Legendre quadrature between break points; jumps are one-sided limits at the keyframes "
        "(a jump of Ω or Ω̇ is an impulsive or stepped torque that ∫|τ|² does not see). scipy's RotationSpline is measured "
        "through its <code>(t, order)</code> interface. "
        f"Curves that could not be built: {', '.join(failed) or 'none'}.</p>"
        + html_table(sh, summary, scsv)
        + f"<h3>Refinement</h3><p>One trial ({name} steps, {step} rad, seed {seed}): the optimum over finer spline spaces. "
        "The spaces are nested (each knot vector refines the previous), so the energies cannot rise; the acceleration column "
        "converges toward the Riemannian cubic (Noakes, Heinzinger &amp; Paden 1989), the least ∫|Ω̇|² over all curves through "
        "the keyframes, and the torque column toward the least ∫|τ|². Relative excess of ∫|Ω̇|² over "
        f"the finest space: " + ", ".join(f"kpi {k}: {d:.2e}" for k, d in zip(REFINEMENT, drop)) + ".</p>"
        + html_table(rh, ref, rcsv)
        + "<h3>A slew</h3><p>The spacecraft case: body inertia "
        + "[" + "; ".join(", ".join(f"{v:g}" for v in row) for row in SPACECRAFT_INERTIA) + "] kg·m² (products of inertia), "
        f"from the identity to 150° about (1, 2, 2)/3 in {s0.times[-1]:g} s, body rate "
        f"({', '.join(f'{v:g}' for v in s0.start_rate)}) rad/s at the start and ({', '.join(f'{v:g}' for v in s0.end_rate)}) rad/s "
        "at the end; then the same through two waypoints; last, a long slew with fast end rates (inertia diag(1, 2, 3), "
        f"{LONG_SLEW.times[-1]:g} s, |Ω₀| = {np.linalg.norm(LONG_SLEW.start_rate):.2f} rad/s). The problem is not convex: "
        "from <code>interpolate</code>'s curve alone the solver stops in a poor basin there (several times "
        "Shoemake's ∫|τ|²), so for torque on open curves it also starts from the clamped cumulative Hermite spline and keeps the "
        f"lower optimum (the report's <code>chosen_start</code>; the curve found turns ∫|Ω|dt = {turned['min-torque']:.2f} rad, "
        f"Shoemake's {turned['Shoemake']:.2f} rad). Two starts are not a proof of a global optimum. "
        "Every method is built to meet those ends: the minimum-energy "
        "B-splines with <code>start=(\"clamped\", Ω₀), end=(\"clamped\", Ωₙ)</code>; the cumulative Hermite "
        "(<code>qc.Hermite</code>, with waypoints <code>qc.HermiteSpline</code> with its own interior rates); Shoemake's "
        "slerp Bézier with inner controls b₁ = q₀·Exp(hΩ₀/3), b₂ = q₁·Exp(−hΩ₁/3) (Exp of a rotation vector; the curve "
        "leaves b₀ at Ω = (6/h)·log(b₀⁻¹b₁), log on S³, as each of the three de Casteljau levels adds one log), with waypoints Shoemake's spline with those end controls; squad with end inner "
        "points s₀ = q₀ exp(hΩ₀/4 − L₀/2), sₙ = qₙ exp(Lₙ₋₁/2 − hΩₙ/4) (S³, L the log of the end segment). "
        f"Largest end-rate or attitude miss of any method: {worst_miss:.1e}.</p>"
        + html_table(th, srows, tcsv)
        + f'<div class="claim"><p>Computed from the table:</p><ul>{lines}</ul></div>'
        + '<figure><img src="minimum_torque_slew.png" alt="torque of the slews"><figcaption>|τ(t)| of each method on the '
        "slews (dotted: waypoint times).</figcaption></figure>"
    )
    return Section(html, [raw, scsv, rcsv, tcsv, "minimum_torque_slew.png"])
