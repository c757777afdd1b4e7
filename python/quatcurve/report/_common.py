"""Shared helpers of the report sections: random control polygons, the interpolating spline
used as "ours", measurements by quatcurve.dynamics, and matplotlib figures."""

from __future__ import annotations

from typing import Any, Dict

import numpy as np
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import dynamics


def figure(figsize: Any) -> Any:
    """A matplotlib ``Figure`` on its own Agg canvas (:func:`quatcurve.plot._figure`): the report
    selects no backend and leaves pyplot's figures alone, so building it from a program or a
    notebook changes nothing there."""
    from ..plot import _figure

    return _figure(figsize)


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
    """Energies, peaks and joint jumps (max |ΔΩ|, max |ΔΩ̇|, Σ|IΔΩ|) of any curve by
    quatcurve.dynamics: ours, a baseline, or scipy's RotationSpline (through its ``(t, order)``
    interface, body-frame rates)."""
    s = dynamics.summarize(curve, inertia)
    return {"E_alpha": s.acceleration_energy, "E_tau": s.torque_energy, "peak_alpha": s.peak_acceleration, "peak_tau": s.peak_torque,
            "jump_omega": s.max_omega_jump, "jump_alpha": s.max_alpha_jump, "impulse": s.joint_impulse}
