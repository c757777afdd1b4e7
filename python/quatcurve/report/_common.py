"""Shared helpers of the report sections: random control polygons, the interpolating spline
used as "ours", measurements of scipy's RotationSpline, and matplotlib setup."""

from __future__ import annotations

from typing import Any, Callable, Dict, Tuple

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
    """Energies and peaks of a quatcurve curve (ours or a baseline), by quatcurve.dynamics."""
    s = dynamics.summarize(curve, inertia)
    return {"E_alpha": s.acceleration_energy, "E_tau": s.torque_energy, "peak_alpha": s.peak_acceleration, "peak_tau": s.peak_torque}


def _leggauss(n: int) -> Tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n)


def scipy_measure(spline: RotationSpline, times: np.ndarray, inertia: np.ndarray, nodes: int = 24, peak_samples: int = 400) -> Dict[str, float]:
    """The same measures for scipy's RotationSpline: Gauss–Legendre with ``nodes`` points per
    segment (smooth there), peaks by dense sampling (``peak_samples`` per segment). scipy gives
    the body-frame angular rate and acceleration (checked against finite differences of its
    rotations in the test suite)."""
    x, w = _leggauss(nodes)
    ea = et = 0.0
    pa = pt = 0.0
    for a, b in zip(times[:-1], times[1:]):
        ts = 0.5 * (a + b) + 0.5 * (b - a) * x
        wa, ww = _scipy_body(spline, ts)
        tau = _torque(wa, ww, inertia)
        ea += 0.5 * (b - a) * np.sum(w * np.sum(ww**2, axis=1))
        et += 0.5 * (b - a) * np.sum(w * np.sum(tau**2, axis=1))
        ts = np.linspace(a, b, peak_samples)
        ts[-1] = b - 1e-12 * (b - a)
        wa, ww = _scipy_body(spline, ts)
        pa = max(pa, float(np.max(np.linalg.norm(ww, axis=1))))
        pt = max(pt, float(np.max(np.linalg.norm(_torque(wa, ww, inertia), axis=1))))
    return {"E_alpha": ea, "E_tau": et, "peak_alpha": pa, "peak_tau": pt}


def _scipy_body(spline: RotationSpline, ts: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Body-frame Ω, Ω̇ of a scipy RotationSpline (what it returns)."""
    return spline(ts, 1), spline(ts, 2)


def _torque(omega: np.ndarray, alpha: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    # plotting/measuring scipy's curve only: τ = IΩ̇ + Ω × IΩ (quatcurve.dynamics does ours)
    return alpha @ inertia.T + np.cross(omega, omega @ inertia.T)


def scipy_jumps(spline: RotationSpline, times: np.ndarray) -> np.ndarray:
    """``[t, |ΔΩ|, |ΔΩ̇|]`` at interior keyframes of a RotationSpline: one-sided limits
    extrapolated linearly from values δ and 2δ inside each segment (δ = 1e-6), error O(δ²)."""
    rows = []
    for t in times[1:-1]:
        d = 1e-6
        ts = np.array([t - 2 * d, t - d, t + d, t + 2 * d])
        w, a = _scipy_body(spline, ts)
        wl, wr = 2 * w[1] - w[0], 2 * w[2] - w[3]
        al, ar = 2 * a[1] - a[0], 2 * a[2] - a[3]
        rows.append([t, float(np.linalg.norm(wr - wl)), float(np.linalg.norm(ar - al))])
    return np.array(rows)
