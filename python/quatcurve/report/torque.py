"""§6.1 of the paper: torque (angular acceleration) of our curves against the slerp-based ones.

Two experiments, each over random control polygons with fixed seeds and a fixed physical
angle per step (``STEPS``), ``ctx.trials`` trials per step size:

1. *Same control rotations*: our cumulative cubic Bézier against Shoemake's slerp de Casteljau
   Bézier on the same four control rotations over [0, 1].
2. *Same keyframes*: splines through 8 keyframes at t = 0..7 — ours (C² cubic B-spline through
   the keyframes), Shoemake's spline (shortening 1/3), squad, Schlag's B-spline made to
   interpolate, and scipy's RotationSpline.

Measures: E_α = ∫|Ω̇|² dt, E_τ = ∫|τ|² dt for the inertia ``INERTIA`` (body frame), peak |Ω̇|.
Reported as ratios *ours ÷ theirs* per trial (below 1: ours needs less), with median and
quartiles. The paper's words are then checked against the numbers.
"""

from __future__ import annotations

from typing import Dict, Iterator, List, Optional, Tuple

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc
from quatcurve import baselines as qb

from . import Context, Section, html_table, section
from ._common import OURS_SPLINE_NOTE, figure, measure, ours_spline, random_polygon

#: physical angle (rad) between consecutive control rotations / keyframes
STEPS = {"small": 0.2, "medium": 1.0, "large": 2.5}
QUICK_STEPS = {"small": 0.2, "large": 2.5}
#: Bézier experiment only (full setting): control polygons whose S³ edges are longer than π/2,
#: i.e. physical steps above π taken "the long way" (signs kept as generated, ``keep_signs=True``
#: for both curves) — the paper's "edges of relatively large lengths" on S³.
LONG_WAY = {"very large (long way)": 5.0}
#: body inertia tensor for the torque (principal moments 1, 2, 3 kg·m²)
INERTIA = np.diag([1.0, 2.0, 3.0])
MEASURES = ("E_alpha", "E_tau", "peak_alpha")
MEASURE_NAMES = {"E_alpha": "∫|Ω̇|²dt", "E_tau": "∫|τ|²dt", "peak_alpha": "max|Ω̇|"}
PLOT_NAMES = {"E_alpha": "∫|dΩ/dt|² dt", "E_tau": "∫|τ|² dt", "peak_alpha": "max |dΩ/dt|"}
N_KEYS = 8


def _quartiles(x: np.ndarray) -> List[float]:
    return [float(v) for v in np.percentile(x, [25, 50, 75])]


def bezier_trials(ctx: Context, steps: Dict[str, float]) -> List[List[object]]:
    """Per trial: step name, step, seed, and our/Shoemake values of each measure."""
    rows = []
    for si, (name, step) in enumerate(steps.items()):
        for k in range(ctx.trials):
            seed = ctx.seed + 1000 * si + k
            ctrl = random_polygon(np.random.default_rng(seed), 4, step)
            keep = name in LONG_WAY
            ours = measure(qc.Bezier(ctrl, keep_signs=keep), INERTIA)
            theirs = measure(qb.SlerpBezier(ctrl, keep_signs=keep), INERTIA)
            rows.append([name, step, seed] + [ours[m] for m in MEASURES] + [theirs[m] for m in MEASURES])
    return rows


SPLINES = ("shoemake", "squad", "schlag", "scipy")
# joint jumps (after the measures in each trial row): an energy between joints does not see them
JUMPS = ("jump_omega", "jump_alpha", "impulse")
JUMP_NAMES = {"jump_omega": "max|ΔΩ| (rad/s)", "jump_alpha": "max|ΔΩ̇| (rad/s²)", "impulse": "Σ|IΔΩ| (N·m·s)"}


def keyframe_trials(ctx: Context, steps: Dict[str, float], trials: Optional[int] = None) -> Iterator[Tuple[str, float, int, Rotation]]:
    """The keyframes of the spline experiment: per step size and trial (the first ``trials``,
    default ``ctx.trials``), ``(step name, step, seed, keys)``, ``N_KEYS`` keys at t = 0, 1, …"""
    for si, (name, step) in enumerate(steps.items()):
        for k in range(ctx.trials if trials is None else min(trials, ctx.trials)):
            seed = ctx.seed + 50_000 + 1000 * si + k
            yield name, step, seed, random_polygon(np.random.default_rng(seed), N_KEYS, step)


def spline_trials(ctx: Context, steps: Dict[str, float]) -> List[List[object]]:
    """Per trial and competitor: step name, step, seed, competitor, ours and theirs per measure
    (NaN where the competitor could not be built, e.g. no convergence)."""
    rows = []
    times = np.arange(N_KEYS, dtype=float)
    for name, step, seed, keys in keyframe_trials(ctx, steps):
        try:
            ours = measure(ours_spline(times, keys), INERTIA)
        except ValueError:
            ours = {m: float("nan") for m in MEASURES + JUMPS}
        for comp in SPLINES:
            try:
                if comp == "shoemake":
                    r = measure(qb.ShoemakeSpline(times, keys), INERTIA)
                elif comp == "squad":
                    r = measure(qb.Squad(times, keys), INERTIA)
                elif comp == "schlag":
                    r = measure(qb.SchlagBSpline(keys, times=times, interpolate=True), INERTIA)
                else:
                    r = measure(RotationSpline(times, keys), INERTIA)
            except ValueError:
                r = {m: float("nan") for m in MEASURES + JUMPS}
            rows.append([name, step, seed, comp] + [ours[m] for m in MEASURES] + [r[m] for m in MEASURES]
                        + [ours[m] for m in JUMPS] + [r[m] for m in JUMPS])
    return rows


def _verdicts(bez: np.ndarray, steps: Dict[str, float]) -> str:
    """Plain statements about the paper's two claims, computed from the Bézier ratios."""
    out = []
    for name in steps:
        sel = bez[name]
        for m in MEASURES:
            r = sel[m]
            within = float(np.mean(np.abs(r - 1.0) <= 0.05))
            q1, med, q3 = _quartiles(r)
            better = float(np.mean(r < 1.0))
            out.append((name, m, within, med, q1, q3, better, float(np.mean(r < 0.5))))
    lines = []
    for name, m, within, med, q1, q3, better, much in out:
        label = MEASURE_NAMES[m]
        if name == "small":
            holds = within >= 0.9
            lines.append(
                f"<li><b>Small steps ({steps[name]} rad), {label}</b>: ours ÷ Shoemake has median {med:.3f} "
                f"(quartiles {q1:.3f}–{q3:.3f}); {100 * within:.0f}% of trials are within ±5%. "
                f"“Within ±5% for small variations” <b>{'holds' if holds else 'does not hold'}</b> here"
                f"{'' if holds else ' for every trial'}.</li>"
            )
        else:
            holds = med < 0.8 and better >= 0.75
            lines.append(
                f"<li><b>{name.capitalize()} steps ({steps[name]} rad), {label}</b>: ours ÷ Shoemake has median {med:.3f} "
                f"(quartiles {q1:.3f}–{q3:.3f}); ours is lower in {100 * better:.0f}% of trials, less than half in {100 * much:.0f}%. "
                + (f"“Much better when the variations are large” <b>{'holds' if holds else 'does not hold'}</b> (criterion: median ratio &lt; 0.8 and ours lower in ≥ 75% of trials)."
                   if name in ("large",) or name in LONG_WAY else "")
                + "</li>"
            )
    return "<ul>" + "".join(lines) + "</ul>"


def _split(rows: List[List[object]], steps: Dict[str, float]):
    res = {}
    for name in steps:
        sel = [r for r in rows if r[0] == name]
        res[name] = {m: np.array([r[3 + i] / r[6 + i] for r in sel]) for i, m in enumerate(MEASURES)}
    return res


@section("§6.1 torque: our cubic Bézier vs Shoemake's on the same control rotations", order=30)
def torque_bezier(ctx: Context) -> Section:
    steps = QUICK_STEPS if ctx.quick else {**STEPS, **LONG_WAY}
    rows = bezier_trials(ctx, steps)
    header = ["step", "step_rad", "seed"] + [f"ours_{m}" for m in MEASURES] + [f"shoemake_{m}" for m in MEASURES]
    raw = ctx.write_csv("torque_bezier_trials.csv", header, rows)
    ratios = _split(rows, steps)
    summary = []
    for name, step in steps.items():
        for m in MEASURES:
            q1, med, q3 = _quartiles(ratios[name][m])
            summary.append([name, step, MEASURE_NAMES[m], len(ratios[name][m]), med, q1, q3,
                            float(np.min(ratios[name][m])), float(np.max(ratios[name][m])), float(np.mean(np.abs(ratios[name][m] - 1) <= 0.05))])
    sh = ["step", "step (rad)", "measure", "trials", "median ours÷Shoemake", "Q1", "Q3", "min", "max", "fraction within ±5%"]
    scsv = ctx.write_csv("torque_bezier_summary.csv", sh, summary)
    fig = figure((11, 3.4))
    axes = fig.subplots(1, len(MEASURES))
    for ax, m in zip(axes, MEASURES):
        ax.boxplot([ratios[n][m] for n in steps])
        ax.set_xticks(range(1, len(steps) + 1), [f"{n}\n{s} rad" for n, s in steps.items()])
        ax.axhline(1.0, color="k", lw=0.6)
        ax.axhspan(0.95, 1.05, color="g", alpha=0.15)
        ax.set_title(f"{PLOT_NAMES[m]}: ours ÷ Shoemake")
    fig.tight_layout()
    fig.savefig(ctx.path("torque_bezier.png"), dpi=110)
    html = (
        "<p>Random cubic control polygons (4 control rotations, every step exactly the stated physical "
        f"angle about a random axis; in the “long way” setting consecutive control quaternions are more than π/2 apart on S³, "
        f"i.e. physical steps above π kept as generated), {ctx.trials} trials per step size, seeds {ctx.seed}+…; inertia diag(1, 2, 3). "
        "Our cumulative Bézier (<code>qc.Bezier</code>) against Shoemake's slerp de Casteljau Bézier "
        "(<code>qc.baselines.SlerpBezier</code>) on the same control rotations over t ∈ [0, 1]. "
        "Energies by adaptive Gauss–Legendre (rel. tol. 1e-11 per piece), peaks by dense sampling + refinement. "
        "The green band is ±5%.</p>"
        '<img src="torque_bezier.png" alt="ratios">'
        + html_table(sh, summary, scsv)
        + '<div class="claim"><p>The paper: “Our cubic quaternion curves generate a similar amount of torque (in the range of ±5%) '
        "to that of Shoemake when the control unit quaternions have small angular variations. However, our curves perform "
        "much better when the variations are large.” Checked:</p>"
        + _verdicts(ratios, steps)
        + "</div>"
    )
    return Section(html, ["torque_bezier.png", raw, scsv])


@section("§6.1 torque: splines through the same keyframes", order=31)
def torque_splines(ctx: Context) -> Section:
    steps = QUICK_STEPS if ctx.quick else STEPS
    rows = spline_trials(ctx, steps)
    header = (["step", "step_rad", "seed", "competitor"] + [f"ours_{m}" for m in MEASURES] + [f"theirs_{m}" for m in MEASURES]
              + [f"ours_{m}" for m in JUMPS] + [f"theirs_{m}" for m in JUMPS])
    raw = ctx.write_csv("torque_splines_trials.csv", header, rows)
    jumps = _jump_table(rows, steps)
    jh = ["step", "step (rad)", "curve", "trials"] + [f"median {JUMP_NAMES[m]}" for m in JUMPS]
    jcsv = ctx.write_csv("torque_splines_joints.csv", jh, jumps)
    summary = []
    for name, step in steps.items():
        for comp in SPLINES:
            sel = [r for r in rows if r[0] == name and r[3] == comp]
            for i, m in enumerate(MEASURES):
                r = np.array([x[4 + i] / x[7 + i] for x in sel])
                ok = r[np.isfinite(r)]
                if ok.size == 0:
                    summary.append([name, step, comp, MEASURE_NAMES[m], 0, float("nan"), float("nan"), float("nan"), float("nan")])
                    continue
                q1, med, q3 = _quartiles(ok)
                summary.append([name, step, comp, MEASURE_NAMES[m], int(ok.size), med, q1, q3, float(np.mean(ok < 1.0))])
    sh = ["step", "step (rad)", "competitor", "measure", "trials", "median ours÷theirs", "Q1", "Q3", "fraction ours lower"]
    scsv = ctx.write_csv("torque_splines_summary.csv", sh, summary)
    failed = {c: sum(1 for r in rows if r[3] == c and not np.isfinite(r[7])) for c in SPLINES}
    ours_failed = len({r[2] for r in rows if not np.isfinite(r[4])})
    fails = ", ".join(f"{c}: {n}" for c, n in failed.items() if n) or "none"
    statements = []
    for name, step in steps.items():
        for comp in SPLINES:
            e = [r for r in summary if r[0] == name and r[2] == comp and r[3] == MEASURE_NAMES["E_alpha"]][0]
            p = [r for r in summary if r[0] == name and r[2] == comp and r[3] == MEASURE_NAMES["peak_alpha"]][0]
            if not e[4]:
                continue
            statements.append(
                f"<li>{name} steps ({step} rad) vs {comp}: ours needs {_pct(e[5])} ∫|Ω̇|²dt (median; lower in "
                f"{100 * e[8]:.0f}% of trials) and {_pct(p[5])} peak |Ω̇|.</li>"
            )
    html = (
        f"<p>{N_KEYS} keyframes at t = 0, 1, …, {N_KEYS - 1}, consecutive keyframes exactly the stated physical angle apart "
        f"about random axes; {ctx.trials} trials per step size. {OURS_SPLINE_NOTE} Competitors: Shoemake's spline "
        "(Bisect/Double control points, shortening 1/3), squad, Schlag's slerp de Boor B-spline (control rotations "
        "found by fixed-point iteration so that it passes through the keyframes), and scipy's RotationSpline "
        "(measured by the same <code>quatcurve.dynamics</code> functions through its <code>(t, order)</code> interface). "
        f"Ratios are ours ÷ theirs (below 1: ours needs less). Trials where a curve could not be built "
        f"(no convergence) are left out: ours {ours_failed}, competitors {fails}.</p>"
        + html_table(sh, summary, scsv)
        + '<div class="claim"><p>In words (computed from the table):</p><ul>' + "".join(statements) + "</ul></div>"
        + "<p>At the keyframes (the joints) the energies above see nothing: a jump ΔΩ of the angular velocity "
        "is an impulsive torque (the angular momentum IΩ changes by IΔΩ at once), a jump of Ω̇ a step in the "
        "torque. Medians over the same trials (<code>dynamics.summarize</code>; numbers at rounding level mean none):</p>"
        + html_table(jh, jumps, jcsv)
    )
    return Section(html, [raw, scsv, jcsv])


def _jump_table(rows: List[List[object]], steps: Dict[str, float]) -> List[List[object]]:
    """Per step and curve (ours, then each competitor): trials and the median of each joint jump."""
    ours_at, theirs_at = 4 + 2 * len(MEASURES), 4 + 2 * len(MEASURES) + len(JUMPS)
    out = []
    for name, step in steps.items():
        sel = [r for r in rows if r[0] == name]
        ours = {r[2]: r[ours_at:theirs_at] for r in sel}  # one per trial (seed)
        groups = [("ours", list(ours.values()))] + [(c, [r[theirs_at:] for r in sel if r[3] == c]) for c in SPLINES]
        for curve, vals in groups:
            a = np.array(vals, dtype=float).reshape(-1, len(JUMPS))
            ok = a[np.isfinite(a).all(axis=1)]
            out.append([name, step, curve, int(len(ok))] + [float(np.median(ok[:, j])) if len(ok) else float("nan") for j in range(len(JUMPS))])
    return out


def _pct(ratio: float) -> str:
    """'12% less' / '3% more' for a ratio ours ÷ theirs."""
    d = 100 * (1 - ratio)
    return f"{abs(d):.0f}% {'less' if d >= 0 else 'more'}"
