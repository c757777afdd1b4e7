"""Rigid-body dynamics along any curve: ours, :mod:`quatcurve.baselines`, or any callable with
scipy's ``RotationSpline`` interface ``f(t, order)``.

Body frame, physical units: torque ``τ = I Ω̇ + Ω × (I Ω)`` for an inertia tensor ``I`` (3×3,
body frame; default the identity), energies ``∫|Ω̇|² dt`` and ``∫|τ|² dt`` by adaptive
Gauss–Legendre quadrature per piece between the curve's break points (default relative
tolerance 1e-11 per piece; total accurate to well within 1e-8 relative), peaks ``max|Ω̇|`` and
``max|τ|`` by dense sampling plus golden-section refinement, and the jumps of ``Ω`` and ``Ω̇`` at
the joints. All numbers come from ``quatcurve::dynamics`` in the Rust core.

Other curves: every function also takes a callable ``f`` with scipy's interface — ``f(t)`` a
``Rotation``, ``f(t, 1)`` the body angular velocity Ω (rad/s), ``f(t, 2)`` the body angular
acceleration Ω̇ (rad/s²) — such as ``scipy.spatial.transform.RotationSpline`` (whose rates are body
frame: ``f(t, 1) = 2 q⁻¹ q'``, checked against finite differences in the test suite). Its break
points are ``f.times`` (scipy's keyframe times) or given with :func:`from_callable`. Every
function here, :func:`summarize` and :func:`joint_jumps` included, takes such a callable directly
(:func:`energy_gradient` excepted: it differentiates our own control rotations). The core calls
``f`` once per order for each batch of times (time by time when it does not take arrays), so this
is slower than for our curves (it is for comparisons).

>>> import numpy as np, quatcurve as qc
>>> from quatcurve import dynamics
>>> from scipy.spatial.transform import Rotation as R
>>> c = qc.Bezier(R.from_rotvec([[0, 0, 0], [0, 0, 0], [0, 0, 1]]))   # angle t², Ω̇ = 2
>>> round(dynamics.acceleration_energy(c), 12)
4.0
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Tuple

import numpy as np

from . import _native
from ._convert import _numeric, as_count, as_eval_times, as_flag, as_real, as_sorted, as_times, as_world, reindex_t_error

__all__ = [
    "Summary",
    "from_callable",
    "acceleration_energy",
    "torque_energy",
    "energy_gradient",
    "peak_acceleration",
    "peak_torque",
    "torque",
    "joint_jumps",
    "breakpoints",
    "summarize",
]


class _Callable:
    """A callable curve as :func:`from_callable` returns it (holds the native adaptor)."""

    def __init__(self, native: "_native.NativeCurve", f: Any) -> None:
        self._native = native
        self.f = f

    def __repr__(self) -> str:
        a, b = self._native.domain()
        return f"<quatcurve.dynamics.from_callable({type(self.f).__name__}) on [{a:g}, {b:g}]>"


def from_callable(f: Any, breakpoints: Optional[Any] = None, max_order: int = 2) -> Any:
    """``f(t, order)`` (scipy ``RotationSpline``'s interface, see the module docs) as a curve for
    every function here. ``breakpoints``: the strictly increasing times where ``f``'s pieces join,
    domain ends included (default ``f.times``). ``max_order=3`` when ``f(t, 3)`` gives the body
    angular jerk Ω̈ (rad/s³): :func:`joint_jumps` then corrects its one-sided values with it;
    with the default 2 (scipy's splines) it extrapolates Ω̇ linearly from δ and 2δ inside each
    piece instead (also error O(δ²)).

    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation as R, RotationSpline
    >>> s = RotationSpline([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]]))
    >>> round(acceleration_energy(s), 9)   # one axis at a constant rate: no acceleration
    0.0
    >>> from_callable(s)
    <quatcurve.dynamics.from_callable(RotationSpline) on [0, 2]>
    """
    if isinstance(f, _Callable):
        return f
    if not callable(f):
        raise TypeError(f"curve must be a quatcurve curve or a callable f(t, order), got {type(f).__name__}")
    if breakpoints is None:
        breakpoints = getattr(f, "times", None)
        if breakpoints is None:
            raise TypeError("a callable curve needs its break points: give from_callable(f, breakpoints) "
                            "(scipy's RotationSpline has them as f.times)")
    bp = as_sorted(breakpoints, "breakpoints", strict=True)  # the core never sees them to check
    order = as_count(max_order, "max_order")
    return _Callable(_native.callable_curve(f, bp, order), f)


def _native_of(curve: Any) -> "_native.NativeCurve":
    n = getattr(curve, "_native", None)
    if isinstance(n, _native.NativeCurve):
        return n
    return from_callable(curve)._native


def _inertia(inertia: Optional[Any]) -> Optional[np.ndarray]:
    if inertia is None:
        return None
    a = _numeric(inertia, "inertia")
    if a.shape == (3,):
        a = np.diag(a)
    if a.shape != (3, 3):
        raise ValueError(f"inertia must have shape (3, 3) or (3,) (principal moments), got {a.shape}")
    return np.ascontiguousarray(a)


def _finite(value: float, what: str, blame: str) -> None:
    """``ValueError`` naming ``blame`` when a measure overflowed float range (never a silent inf)."""
    if not np.isfinite(value):
        raise ValueError(f"{blame}: the {what} is beyond float range ({value}); rates or {blame} too large")


def acceleration_energy(curve: Any, rel_tol: float = 1e-11, full: bool = False) -> Any:
    """``∫|Ω̇|² dt`` (rad²/s³) over the domain; ``full=True``: ``(value, error_estimate, evaluations)``."""
    r = _native.acceleration_energy(_native_of(curve), as_real(rel_tol, "rel_tol", 0.0, strict=True))
    _finite(r[0], "acceleration energy", "curve")
    return r if as_flag(full, "full") else r[0]


def torque_energy(curve: Any, inertia: Optional[Any] = None, rel_tol: float = 1e-11, full: bool = False) -> Any:
    """``∫|τ|² dt`` with ``τ = I Ω̇ + Ω × (I Ω)``; ``inertia`` 3×3 or 3 principal moments.

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.Bezier(R.from_rotvec([[0, 0, 0], [0, 0, 0], [0, 0, 1]]))
    >>> round(torque_energy(c, inertia=[1, 1, 3]), 12)   # about z: τ = 3·2
    36.0
    """
    r = _native.torque_energy(_native_of(curve), _inertia(inertia), as_real(rel_tol, "rel_tol", 0.0, strict=True))
    _finite(r[0], "torque energy", "inertia")
    return r if as_flag(full, "full") else r[0]


def energy_gradient(curve: Any, energy: str = "acceleration", inertia: Optional[Any] = None) -> np.ndarray:
    """The gradient of the curve's energy with respect to its control rotations, for your own
    optimisers: row i is ``∂E/∂δ_i`` (shape ``(n, 3)``) under ``q_i ← q_i Exp(δ_i)`` (δ a body
    rotation vector, rad), ``E`` the Gauss–Legendre sum the library's solvers minimise
    (``energy="acceleration"``: ``∫|Ω̇|² dt``; ``"torque"``: ``∫|τ|² dt`` with ``inertia``),
    per span the rule of :meth:`BSpline.minimum_energy` for the curve's order. Needs a
    :class:`BSpline` on explicit knots (``fit``, ``interpolate``, ``minimum_energy``,
    ``BSpline(..., knots=...)``; uniform-knot B-splines' phantom end controls are not free).

    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 1, 0.5], [0, 1, 1]])
    >>> c = qc.BSpline(keys, 4, [0, 0, 0, 0, 1, 2, 2, 2, 2])
    >>> qc.dynamics.energy_gradient(c).shape
    (5, 3)
    """
    if energy not in ("acceleration", "torque"):
        raise ValueError(f"energy must be 'acceleration' or 'torque', got {energy!r}")
    if (energy == "torque") != (inertia is not None):
        raise ValueError("inertia is required for energy='torque' and only used with it")
    from ._bspline import BSpline

    if not isinstance(curve, BSpline) or curve._kwargs.get("knots") is None:
        raise ValueError("energy_gradient needs a BSpline on explicit knots")
    g = _native.energy_gradient(_native_of(curve), _inertia(inertia), int(curve.order))
    if len(g) != len(curve._args[0]):  # (every control of explicit knots is active somewhere)
        raise ValueError("energy_gradient needs a BSpline on explicit knots")
    return g


def peak_acceleration(curve: Any, samples: int = 64) -> Tuple[float, float]:
    """``(max|Ω̇|, t)`` (rad/s²)."""
    return _native.peak_acceleration(_native_of(curve), as_count(samples, "samples"))


def peak_torque(curve: Any, inertia: Optional[Any] = None, samples: int = 64) -> Tuple[float, float]:
    """``(max|τ|, t)``."""
    r = _native.peak_torque(_native_of(curve), _inertia(inertia), as_count(samples, "samples"))
    _finite(r[0], "peak torque", "inertia")
    return r


def torque(curve: Any, t: Any, inertia: Optional[Any] = None, frame: str = "body") -> np.ndarray:
    """Torque at times ``t``: ``t.shape + (3,)``, body frame or ``frame="world"`` (``R τ``)."""
    world = as_world(frame)
    ts, _ = as_eval_times(t)
    try:
        tau = _native.torque(_native_of(curve), ts, _inertia(inertia), world)
    except ValueError as e:
        raise reindex_t_error(e, ts.shape) from None
    bad = ~np.isfinite(tau).reshape(-1, 3).all(axis=1)
    if bad.any():
        raise ValueError(f"inertia: the torque at t[{int(np.argmax(bad))}] is beyond float range; rates or inertia too large")
    return tau


def joint_jumps(curve: Any, at: Optional[Any] = None) -> np.ndarray:
    """One row per joint: ``[t, |ΔΩ|, |ΔΩ̇|, max|Ω|, max|Ω̇|]`` (one-sided limits). Joints are the
    curve's interior break points, or the times ``at`` (strictly increasing, inside the domain).

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.PiecewiseSlerp([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1], [1, 0, 1]]))
    >>> bool(joint_jumps(c)[0, 1] > 0.5)    # piecewise slerp jumps in Ω
    True
    >>> joint_jumps(c, at=[0.5, 1.0])[:, 0]
    array([0.5, 1. ])
    """
    if at is None:
        return _native.joint_jumps(_native_of(curve))
    return _native.joint_jumps(_native_of(curve), as_times(at, "at"))


def breakpoints(curve: Any) -> np.ndarray:
    """The times where the curve's pieces join, domain ends included."""
    return _native.breakpoints(_native_of(curve))


class Summary(NamedTuple):
    """Energies, peaks, joint jumps and end-rate misses of one curve.

    The energies and peaks see only the pieces between break points; the jumps say what happens
    at the joints: a jump ``ΔΩ`` of the angular velocity is an impulsive torque (the angular
    momentum ``I Ω`` changes by ``I ΔΩ`` at once), a jump of ``Ω̇`` a step in the torque. So
    piecewise slerp, with ``∫|Ω̇|² dt = 0``, shows its ``max_omega_jump`` and ``joint_impulse``.

    * ``acceleration_energy`` ``∫|Ω̇|² dt`` (rad²/s³), ``torque_energy`` ``∫|τ|² dt``
      ((N·m)²·s), ``peak_acceleration`` ``max|Ω̇|`` (rad/s²), ``peak_torque`` ``max|τ|`` (N·m);
    * ``max_omega_jump`` ``max_j |ΔΩ_j|`` (rad/s) and ``max_alpha_jump`` ``max_j |ΔΩ̇_j|``
      (rad/s²) over the interior break points (0 without any; :func:`joint_jumps`),
      ``joint_impulse`` ``Σ_j |I ΔΩ_j|`` (N·m·s);
    * ``start_rate_miss`` ``|Ω(t_start) − start_rate|``, ``end_rate_miss``
      ``|Ω(t_end) − end_rate|`` (rad/s, body frame) when those rates were asked for, else
      ``None`` (a measure not taken, rather than a NaN that would flow into sums).
    """

    acceleration_energy: float
    torque_energy: float
    peak_acceleration: float
    peak_torque: float
    max_omega_jump: float = 0.0
    max_alpha_jump: float = 0.0
    joint_impulse: float = 0.0
    start_rate_miss: Optional[float] = None
    end_rate_miss: Optional[float] = None


def _rate(rate: Optional[Any], name: str) -> Optional[np.ndarray]:
    if rate is None:
        return None
    a = _numeric(rate, name)
    if a.shape != (3,):
        raise ValueError(f"{name} must have shape (3,) (a body angular velocity, rad/s), got {a.shape}")
    return np.ascontiguousarray(a)


def summarize(curve: Any, inertia: Optional[Any] = None, start_rate: Optional[Any] = None,
              end_rate: Optional[Any] = None) -> Summary:
    """Every measure of :class:`Summary` in one native call; ``start_rate``/``end_rate``: the
    body angular velocities (rad/s) the curve was asked to have at its ends (e.g. a clamped
    spline's or a slew's), whose misses it reports. A callable (scipy's ``RotationSpline``) is
    wrapped once, so the measures share its values at the times they have in common.

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.PiecewiseSlerp([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 3]]))
    >>> s = summarize(c, inertia=[1, 1, 4], end_rate=[0, 0, 0])   # Ω = 1, then 2 rad/s about z
    >>> s.acceleration_energy, round(s.max_omega_jump, 9), round(s.joint_impulse, 9)
    (0.0, 1.0, 4.0)
    >>> round(s.end_rate_miss, 9), s.start_rate_miss
    (2.0, None)
    """
    native = _native_of(curve)
    r = _native.summarize(native, _inertia(inertia), _rate(start_rate, "start_rate"), _rate(end_rate, "end_rate"))
    s = Summary(*r)
    for value, what in ((s.torque_energy, "torque energy"), (s.peak_torque, "peak torque"), (s.joint_impulse, "joint impulse")):
        _finite(value, what, "inertia")
    for value, what in ((s.acceleration_energy, "acceleration energy"), (s.max_omega_jump, "largest rate jump"),
                        (s.max_alpha_jump, "largest acceleration jump")):
        _finite(value, what, "curve")
    return s
