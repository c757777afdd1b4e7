"""Slews, the spacecraft case: attitudes at given times (two, or with waypoints between) and
given body rates at both ends, joined by the minimum-torque B-spline and by the classical
curves built to meet the same ends.

The curves (all through every attitude, all leaving and arriving at the requested body rates
``Ω_0``, ``Ω_n``; ``q' = ½ q Ω``, rates physical, rad/s, body frame):

* ``min-torque``: ``BSpline.minimum_energy(energy="torque", inertia=I, start=("clamped", Ω_0),
  end=("clamped", Ω_n))`` — least ``∫|τ|² dt`` in its B-spline space.
* ``min-acceleration``: the same with ``energy="acceleration"`` (least ``∫|Ω̇|² dt``).
* ``Hermite``: the cumulative Hermite segment ``qc.Hermite(q_0, q_1, Ω_0, Ω_1)`` (paper §5.2);
  with waypoints ``qc.HermiteSpline`` with its own rate estimates inside and ``Ω_0``, ``Ω_n``
  at the ends.
* ``Shoemake``: the slerp Bézier ``(q_0, b_1, b_2, q_1)`` with ``b_1 = q_0 exp(h Ω_0/6)``,
  ``b_2 = q_1 exp(−h Ω_1/6)`` (S³ exp; rotation vector ``h Ω/3``): its end rate is
  ``Ω = (2/h)·3 log(b_0⁻¹ b_1)``. With waypoints Shoemake's spline with those end controls
  (``ShoemakeSpline(..., start_rate=, end_rate=)``).
* ``squad``: ``Squad(..., start_rate=, end_rate=)``, end inner points
  ``s_0 = q_0 exp(h Ω_0/4 − L_0/2)``, ``s_n = q_n exp(L_{n−1}/2 − h Ω_n/4)``.

:func:`measure_slew` gives each curve's ``∫|τ|² dt``, peak ``|τ|``, ``∫|Ω̇|² dt``, largest
jumps of ``Ω`` and ``Ω̇`` at its joints, and its misses of the end rates and the attitudes.
"""

from __future__ import annotations

from typing import Dict, List, NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import baselines as qb
from quatcurve import dynamics

__all__ = ["Slew", "SLEW_METHODS", "slew_curves", "measure_slew", "SlewMeasures", "random_slew", "slew_rows"]

#: the methods in table order
SLEW_METHODS = ("min-torque", "min-acceleration", "Hermite", "Shoemake", "squad")


class Slew(NamedTuple):
    """Attitudes ``rotations`` at ``times`` (two or more), end body rates (rad/s) and the body
    inertia tensor (kg·m²)."""

    times: np.ndarray
    rotations: Rotation
    start_rate: np.ndarray
    end_rate: np.ndarray
    inertia: np.ndarray


def _bezier_slew(s: Slew) -> qb.SlerpBezier:
    """Shoemake's cubic slerp Bézier between the two attitudes with its inner controls set
    from the end rates (rotation vectors ``±h Ω/3``, see the module docs)."""
    h = float(s.times[-1] - s.times[0])
    q0, q1 = s.rotations[0], s.rotations[-1]
    b1 = q0 * Rotation.from_rotvec(h * s.start_rate / 3.0)
    b2 = q1 * Rotation.from_rotvec(-h * s.end_rate / 3.0)
    return qb.SlerpBezier(Rotation.concatenate([q0, b1, b2, q1]), (s.times[0], s.times[-1]))


def _hermite_slew(s: Slew) -> qc.Curve:
    """The cumulative Hermite segment (two attitudes) or spline (waypoints: its own interior
    rate estimates, the requested end rates)."""
    if len(s.times) == 2:
        return qc.Hermite(s.rotations[0], s.rotations[1], s.start_rate, s.end_rate, times=(s.times[0], s.times[1]))
    rates = qc.HermiteSpline(s.times, s.rotations).angular_velocity(s.times)
    rates[0], rates[-1] = s.start_rate, s.end_rate
    return qc.HermiteSpline(s.times, s.rotations, rates)


def slew_curves(s: Slew, knots_per_interval: int = 4) -> Dict[str, qc.Curve]:
    """Every method of :data:`SLEW_METHODS` on the slew ``s`` (module docs)."""
    ends = {"start": ("clamped", s.start_rate), "end": ("clamped", s.end_rate)}
    rates = {"start_rate": s.start_rate, "end_rate": s.end_rate}
    return {
        "min-torque": qc.BSpline.minimum_energy(s.times, s.rotations, "torque", s.inertia, knots_per_interval=knots_per_interval, **ends),
        "min-acceleration": qc.BSpline.minimum_energy(s.times, s.rotations, knots_per_interval=knots_per_interval, **ends),
        "Hermite": _hermite_slew(s),
        "Shoemake": _bezier_slew(s) if len(s.times) == 2 else qb.ShoemakeSpline(s.times, s.rotations, **rates),
        "squad": qb.Squad(s.times, s.rotations, **rates),
    }


class SlewMeasures(NamedTuple):
    """One curve on one slew: ``∫|τ|² dt`` ((N·m)²·s), peak ``|τ|`` (N·m), ``∫|Ω̇|² dt``
    (rad²/s³), the largest ``|ΔΩ|`` (rad/s) and ``|ΔΩ̇|`` (rad/s²) at a joint (0 with none), the
    end-rate miss ``max(|Ω(t_0) − Ω_0|, |Ω(t_n) − Ω_n|)`` (rad/s) and the largest attitude miss
    at the given times (rad)."""

    torque_energy: float
    peak_torque: float
    acceleration_energy: float
    rate_jump: float
    acceleration_jump: float
    end_rate_miss: float
    attitude_miss: float


def measure_slew(curve: qc.Curve, s: Slew) -> SlewMeasures:
    """The :class:`SlewMeasures` of ``curve`` on ``s`` (by :mod:`quatcurve.dynamics`)."""
    sm = dynamics.summarize(curve, s.inertia)
    jumps = dynamics.joint_jumps(curve)
    ends = curve.angular_velocity([s.times[0], s.times[-1]])
    miss = max(float(np.linalg.norm(ends[0] - s.start_rate)), float(np.linalg.norm(ends[1] - s.end_rate)))
    attitude = float(np.max((curve(s.times) * s.rotations.inv()).magnitude()))
    return SlewMeasures(
        sm.torque_energy, sm.peak_torque, sm.acceleration_energy,
        float(jumps[:, 1].max()) if len(jumps) else 0.0, float(jumps[:, 2].max()) if len(jumps) else 0.0,
        miss, attitude,
    )


def random_slew(rng: np.random.Generator, inertia: np.ndarray, waypoints: int = 0, duration: float = 10.0,
                angle: float = 2.0, rate: float = 0.3) -> Slew:
    """A random slew: a random start attitude, ``waypoints + 1`` legs of ``angle`` rad about
    random axes over ``duration`` s (leg times jittered ±20%), end rates of magnitude ``rate``
    rad/s about random axes."""
    def axis() -> np.ndarray:
        v = rng.normal(size=3)
        return v / np.linalg.norm(v)

    q = [Rotation.random(random_state=rng)]
    for _ in range(waypoints + 1):
        q.append(q[-1] * Rotation.from_rotvec(angle * axis()))
    legs = 1.0 + 0.4 * (rng.random(waypoints + 1) - 0.5)
    times = np.concatenate([[0.0], np.cumsum(legs)]) * (duration / legs.sum())
    return Slew(times, Rotation.concatenate(q), rate * axis(), rate * axis(), np.asarray(inertia, dtype=float))


def slew_rows(s: Slew, knots_per_interval: int = 4) -> List[List[object]]:
    """One table row per method: name, then the :class:`SlewMeasures` fields."""
    return [[name, *measure_slew(c, s)] for name, c in slew_curves(s, knots_per_interval).items()]
