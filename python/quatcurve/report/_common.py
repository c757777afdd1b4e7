"""Shared helpers of the report sections: random control polygons, the interpolating spline
used as "ours", measurements by quatcurve.dynamics, scipy RotationSpline's joint jumps, and
matplotlib setup."""

from __future__ import annotations

from typing import Any, Dict, Tuple

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc
from quatcurve import dynamics


def pyplot():
    """matplotlib.pyplot with the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def random_polygon(rng: np.random.Generator, n: int, step: float) -> Rotation:
    """``n`` rotations: a random start, then steps of exactly ``step`` rad (physical angle)
    about uniformly random axes."""
    q = [Rotation.random(random_state=rng)]
    for _ in range(n - 1):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        q.append(q[-1] * Rotation.from_rotvec(step * axis))
    return Rotation.concatenate(q)


OURS_SPLINE_NOTE = "“Ours” is <code>qc.BSpline.interpolate(times, keyframes)</code> (cubic, C², default end conditions)."


def ours_spline(times: np.ndarray, keys: Rotation) -> qc.Curve:
    """Our C² cubic spline through the keyframes (see ``OURS_SPLINE_NOTE``)."""
    return qc.BSpline.interpolate(times, keys)


def measure(curve: Any, inertia: np.ndarray) -> Dict[str, float]:
    """Energies and peaks of any curve by quatcurve.dynamics: ours, a baseline, or scipy's
    RotationSpline (through its ``(t, order)`` interface, body-frame rates)."""
    s = dynamics.summarize(curve, inertia)
    return {"E_alpha": s.acceleration_energy, "E_tau": s.torque_energy, "peak_alpha": s.peak_acceleration, "peak_tau": s.peak_torque}


def _scipy_body(spline: RotationSpline, ts: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Body-frame Ω, Ω̇ of a scipy RotationSpline (what it returns)."""
    return spline(ts, 1), spline(ts, 2)


def scipy_jumps(spline: RotationSpline, times: np.ndarray) -> np.ndarray:
    """``[t, |ΔΩ|, |ΔΩ̇|]`` at interior keyframes of a RotationSpline: one-sided limits
    extrapolated linearly from values δ and 2δ inside each segment (δ = 1e-6), error O(δ²).
    (``quatcurve.dynamics.joint_jumps`` corrects its one-sided values with the next derivative,
    the angular jerk, which scipy's spline does not give.)"""
    rows = []
    for t in times[1:-1]:
        d = 1e-6
        ts = np.array([t - 2 * d, t - d, t + d, t + 2 * d])
        w, a = _scipy_body(spline, ts)
        wl, wr = 2 * w[1] - w[0], 2 * w[2] - w[3]
        al, ar = 2 * a[1] - a[0], 2 * a[2] - a[3]
        rows.append([t, float(np.linalg.norm(wr - wl)), float(np.linalg.norm(ar - al))])
    return np.array(rows)
