r"""Rigid-body dynamics along an orientation curve: torque, energies, peaks and joint jumps.

The curve is one of ours, one of :mod:`quatcurve.baselines`, or any callable with scipy's
``RotationSpline`` interface ``f(t, order)``.

Body frame, physical units: with Ω the body angular velocity (rad/s) and Ω̇ its derivative
(rad/s²), the torque (Euler's equations) for an inertia tensor ``I`` (3×3, body frame, kg·m²;
default the identity) is

.. math::

   \tau = I\,\dot\Omega + \Omega \times (I\,\Omega),

the energies :math:`\int |\dot\Omega|^2\,dt` and :math:`\int |\tau|^2\,dt` are taken by
adaptive Gauss–Legendre quadrature per piece between the curve's break points (default relative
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
    """Wrap a callable with scipy's ``RotationSpline`` interface as a curve for this module.

    ``f(t)`` gives a ``Rotation``, ``f(t, 1)`` the body angular velocity Ω (rad/s), ``f(t, 2)``
    the body angular acceleration Ω̇ (rad/s²). Every function here wraps a callable itself;
    wrap it once yourself to give its break points, or to share one wrapper among several
    calls.

    Parameters
    ----------
    f : callable
        ``f(t, order)`` as above (for example ``scipy.spatial.transform.RotationSpline``).
    breakpoints : array_like, optional
        The strictly increasing times where `f`'s pieces join, domain ends included (default
        ``f.times``, scipy's keyframe times).
    max_order : int, optional
        The highest order `f` gives (default 2, as scipy's splines). With 3, ``f(t, 3)`` is the
        body angular jerk Ω̈ (rad/s³) and :func:`joint_jumps` corrects its one-sided values
        with it; with 2 it extrapolates Ω̇ linearly from δ and 2δ inside each piece instead
        (also error O(δ²)).

    Returns
    -------
    object
        The wrapped curve, accepted as ``curve`` by every function of this module (a curve
        already wrapped is returned as it is).

    Raises
    ------
    TypeError
        If `f` is not callable, or has no ``times`` and no `breakpoints` are given.
    ValueError
        If `breakpoints` is not strictly increasing (``breakpoints[i]``) or `max_order` is
        negative.

    Examples
    --------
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
    """The inertia tensor (3, 3) from a tensor or its principal moments (3,). Finiteness and
    symmetry are checked here, as the core checks them, because the core sees the 3×3 matrix and
    names its row-major index: the message names the index the caller passed (``inertia[1]`` of
    the moments, ``inertia[1, 0]`` of a tensor)."""
    if inertia is None:
        return None
    a = _numeric(inertia, "inertia")
    if a.shape not in ((3,), (3, 3)):
        raise ValueError(f"inertia must have shape (3, 3) or (3,) (principal moments), got {a.shape}")
    bad = ~np.isfinite(a)
    if bad.any():
        where = ", ".join(str(int(i)) for i in np.unravel_index(int(np.argmax(bad)), a.shape))
        raise ValueError(f"inertia[{where}] is not finite (NaN or infinity)")
    if a.shape == (3,):
        return np.diag(a)
    scale = float(np.abs(a).max())
    asym = np.tril(np.abs(a - a.T) > 1e-12 * scale, -1)  # the core's test, first in row-major order
    if asym.any():
        i, j = np.unravel_index(int(np.argmax(asym)), a.shape)
        raise ValueError(f"inertia[{int(i)}, {int(j)}] must be symmetric (inertia[{int(i)}, {int(j)}] = {float(a[i, j])!r}, "
                         f"inertia[{int(j)}, {int(i)}] = {float(a[j, i])!r})")
    return np.ascontiguousarray(a)


def _samples(samples: Any) -> int:
    """The peaks' samples per piece, 2 to 1,000,000 (checked here: the core would say a count of
    "elements" as if an array were too short)."""
    n = as_count(samples, "samples")
    if not 2 <= n <= _MAX_PEAK_SAMPLES:
        raise ValueError(f"samples = {n} is out of range (must be 2 to {_MAX_PEAK_SAMPLES:,} per piece)")
    return n


#: The most samples per piece the peak functions take (the core's limit).
_MAX_PEAK_SAMPLES = 10**6


def _finite(value: float, what: str, blame: str) -> None:
    """``ValueError`` naming ``blame`` when a measure overflowed float range (never a silent inf)."""
    if not np.isfinite(value):
        raise ValueError(f"{blame}: the {what} is beyond float range ({value}); rates or {blame} too large")


def acceleration_energy(curve: Any, rel_tol: float = 1e-11, full: bool = False) -> Any:
    """The acceleration energy ``∫|Ω̇|² dt`` of a curve over its domain (rad²/s³).

    Ω̇ is the body angular acceleration. The integral is taken by adaptive Gauss–Legendre
    quadrature on each piece between the curve's break points, so jumps at the joints cost
    nothing (see :func:`joint_jumps` for them).

    Parameters
    ----------
    curve : quatcurve.Curve or callable
        One of our curves, a curve of :mod:`quatcurve.baselines`, or a callable ``f(t, order)``
        with scipy's ``RotationSpline`` interface (see :func:`from_callable`).
    rel_tol : float, optional
        The relative tolerance of each piece's quadrature (default 1e-11; > 0).
    full : bool, optional
        Return the error estimate and the number of evaluations too.

    Returns
    -------
    float or tuple
        The energy, or with `full` ``(value, error_estimate, evaluations)``.

    Raises
    ------
    ValueError
        If `rel_tol` is not positive, or the energy overflows float range (naming ``curve``).
    TypeError
        If `curve` is not a curve or a callable.

    See Also
    --------
    torque_energy : With an inertia tensor.
    quatcurve.BSpline.minimum_energy : The curve that minimises it.

    Examples
    --------
    A rotation about z by the angle ``t²`` has Ω̇ = 2 rad/s², so 4 over 1 s:

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve import dynamics
    >>> c = qc.Bezier(R.from_rotvec([[0, 0, 0], [0, 0, 0], [0, 0, 1]]))
    >>> value, error, evaluations = dynamics.acceleration_energy(c, full=True)
    >>> round(value, 12), error < 1e-10
    (4.0, True)
    """
    r = _native.acceleration_energy(_native_of(curve), as_real(rel_tol, "rel_tol", 0.0, strict=True))
    _finite(r[0], "acceleration energy", "curve")
    return r if as_flag(full, "full") else r[0]


def torque_energy(curve: Any, inertia: Optional[Any] = None, rel_tol: float = 1e-11, full: bool = False) -> Any:
    """The torque energy ``∫|τ|² dt`` of a rigid body following a curve ((N·m)²·s).

    ``τ = I Ω̇ + Ω × (I Ω)`` is the body-frame torque (Euler's equations) for the inertia
    tensor ``I``, integrated as :func:`acceleration_energy` does.

    Parameters
    ----------
    curve : quatcurve.Curve or callable
        One of our curves, a curve of :mod:`quatcurve.baselines`, or a callable ``f(t, order)``
        with scipy's ``RotationSpline`` interface (see :func:`from_callable`).
    inertia : array_like, shape (3, 3) or (3,), optional
        The inertia tensor in the body frame (kg·m²), or its three principal moments; default
        the identity.
    rel_tol : float, optional
        The relative tolerance of each piece's quadrature (default 1e-11; > 0).
    full : bool, optional
        Return the error estimate and the number of evaluations too.

    Returns
    -------
    float or tuple
        The energy, or with `full` ``(value, error_estimate, evaluations)``.

    Raises
    ------
    ValueError
        If `inertia` is not (3, 3) or (3,), not finite or not symmetric (naming the index as passed:
        ``inertia[i]`` of the moments, ``inertia[i, j]`` of a tensor), `rel_tol` is not positive, or
        the energy overflows float range (naming ``inertia``).
    TypeError
        If `curve` is not a curve or a callable.

    See Also
    --------
    torque : The torque itself.
    peak_torque : Its largest magnitude.

    Examples
    --------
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
    """The gradient of a B-spline's energy with respect to its control rotations.

    For your own optimisers: row i is ``∂E/∂δ_i`` under the body perturbation
    ``q_i ← q_i Exp(δ_i)`` of control i (δ a rotation vector, rad). ``E`` is the Gauss–Legendre
    sum the library's solvers minimise, per span the rule of
    :meth:`quatcurve.BSpline.minimum_energy` for the curve's order: ``∫|Ω̇|² dt`` or
    ``∫|τ|² dt``.

    Parameters
    ----------
    curve : quatcurve.BSpline
        A B-spline on explicit knots (from ``fit``, ``interpolate``, ``minimum_energy`` or
        ``BSpline(..., knots=...)``; the phantom end controls of uniform-knot B-splines are not
        free).
    energy : {"acceleration", "torque"}, optional
        ``"acceleration"`` (default): ``∫|Ω̇|² dt``; ``"torque"``: ``∫|τ|² dt`` with `inertia`.
    inertia : array_like, shape (3, 3) or (3,), optional
        The body-frame inertia tensor or its principal moments; required for (and only used
        with) ``energy="torque"``.

    Returns
    -------
    ndarray, shape (n, 3)
        ``∂E/∂δ_i`` for the n control rotations ``curve.controls`` (energy units per rad): a
        step is ``BSpline(curve.controls * Rotation.from_rotvec(-s * g), curve.order, curve.knots)``.

    Raises
    ------
    ValueError
        If `curve` is not a :class:`quatcurve.BSpline` on explicit knots, `energy` is not one
        of the choices, or `inertia` is given without ``energy="torque"`` or missing with it.

    See Also
    --------
    acceleration_energy : The energy by adaptive quadrature.

    Examples
    --------
    The gradient against a finite difference of the energy:

    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 1, 0.5], [0, 1, 1]])
    >>> knots = [0, 0, 0, 0, 1, 2, 2, 2, 2]
    >>> g = qc.dynamics.energy_gradient(qc.BSpline(keys, 4, knots))
    >>> g.shape
    (5, 3)
    >>> h = 1e-6
    >>> moved = R.concatenate([keys[:2], keys[2] * R.from_rotvec([h, 0, 0]), keys[3:]])
    >>> e0 = qc.dynamics.acceleration_energy(qc.BSpline(keys, 4, knots))
    >>> e1 = qc.dynamics.acceleration_energy(qc.BSpline(moved, 4, knots))
    >>> round(float(g[2, 0]), 3), round((e1 - e0) / h, 3)
    (-0.242, -0.242)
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
    """The largest body angular acceleration ``max|Ω̇|`` of a curve, and where.

    Found by dense sampling of every piece between break points, then golden-section
    refinement around the best samples.

    Parameters
    ----------
    curve : quatcurve.Curve or callable
        One of our curves, a curve of :mod:`quatcurve.baselines`, or a callable ``f(t, order)``
        with scipy's ``RotationSpline`` interface (see :func:`from_callable`).
    samples : int, optional
        Samples per piece before refinement (default 64; 2 to 1,000,000).

    Returns
    -------
    peak : float
        ``max|Ω̇|`` (rad/s²).
    t : float
        A time where it is reached.

    Raises
    ------
    ValueError
        If `samples` is below 2 or above 1,000,000 (``samples = n is out of range``).

    See Also
    --------
    peak_torque : With an inertia tensor.

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve import dynamics
    >>> c = qc.Bezier(R.from_rotvec([[0, 0, 0], [0, 0, 0], [0, 0, 1]]))   # angle t²
    >>> peak, t = dynamics.peak_acceleration(c)
    >>> round(peak, 12)
    2.0
    """
    return _native.peak_acceleration(_native_of(curve), _samples(samples))


def peak_torque(curve: Any, inertia: Optional[Any] = None, samples: int = 64) -> Tuple[float, float]:
    """The largest torque magnitude ``max|τ|`` along a curve, and where.

    ``τ = I Ω̇ + Ω × (I Ω)`` (body frame), searched as :func:`peak_acceleration` does.

    Parameters
    ----------
    curve : quatcurve.Curve or callable
        One of our curves, a curve of :mod:`quatcurve.baselines`, or a callable ``f(t, order)``
        with scipy's ``RotationSpline`` interface (see :func:`from_callable`).
    inertia : array_like, shape (3, 3) or (3,), optional
        The inertia tensor in the body frame (kg·m²), or its three principal moments; default
        the identity.
    samples : int, optional
        Samples per piece before refinement (default 64; 2 to 1,000,000).

    Returns
    -------
    peak : float
        ``max|τ|`` (N·m).
    t : float
        A time where it is reached.

    Raises
    ------
    ValueError
        If `inertia` is not (3, 3) or (3,), not finite or not symmetric (naming the index as passed:
        ``inertia[i]`` of the moments, ``inertia[i, j]`` of a tensor), `samples` is outside 2 to
        1,000,000 (``samples = n is out of range``), or the torque overflows float range (naming
        ``inertia``).

    See Also
    --------
    torque : The torque at given times.

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve import dynamics
    >>> c = qc.Bezier(R.from_rotvec([[0, 0, 0], [0, 0, 0], [0, 0, 1]]))   # Ω̇ = 2 about z
    >>> peak, t = dynamics.peak_torque(c, inertia=[1, 1, 3])
    >>> round(peak, 12)
    6.0
    """
    r = _native.peak_torque(_native_of(curve), _inertia(inertia), _samples(samples))
    _finite(r[0], "peak torque", "inertia")
    return r


def torque(curve: Any, t: Any, inertia: Optional[Any] = None, frame: str = "body") -> np.ndarray:
    """The torque that makes a rigid body follow a curve, at given times.

    ``τ = I Ω̇ + Ω × (I Ω)`` (Euler's equations) in the body frame, with Ω and Ω̇ the body
    angular velocity and acceleration and ``I`` the body-frame inertia tensor; in the world
    frame ``R τ``.

    Parameters
    ----------
    curve : quatcurve.Curve or callable
        One of our curves, a curve of :mod:`quatcurve.baselines`, or a callable ``f(t, order)``
        with scipy's ``RotationSpline`` interface (see :func:`from_callable`).
    t : float or array_like
        Times inside the curve's domain, of any shape.
    inertia : array_like, shape (3, 3) or (3,), optional
        The inertia tensor in the body frame (kg·m²), or its three principal moments; default
        the identity.
    frame : {"body", "world"}, optional
        The frame of the result (default ``"body"``).

    Returns
    -------
    ndarray, shape ``t.shape + (3,)``
        The torque (N·m).

    Raises
    ------
    ValueError
        If a time is not finite or outside the domain (``t[i]``), `inertia` is not (3, 3) or (3,),
        not finite or not symmetric (naming the index as passed: ``inertia[i]`` of the moments,
        ``inertia[i, j]`` of a tensor), `frame` is not one of the choices, or the torque overflows
        float range (naming ``inertia``).

    See Also
    --------
    torque_energy : Its integral ``∫|τ|² dt``.

    Examples
    --------
    The torque against Euler's equations written out:

    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve import dynamics
    >>> c = qc.Bezier(R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0.3]]))
    >>> I = np.diag([1.0, 2.0, 3.0])
    >>> tau = dynamics.torque(c, [0.25, 0.5], inertia=I)
    >>> k = c.kinematics(np.array([0.25, 0.5]), 2)
    >>> euler = k.alpha @ I + np.cross(k.omega, k.omega @ I)
    >>> bool(np.allclose(tau, euler, rtol=1e-12, atol=0))
    True
    >>> bool(np.allclose(dynamics.torque(c, 0.5, I, frame="world"), c(0.5).apply(tau[1])))
    True
    """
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
    """The jumps of the angular velocity and acceleration at a curve's joints.

    At each joint the one-sided limits of Ω and Ω̇ (body frame) are compared: a jump ``ΔΩ`` is
    an impulsive torque (the angular momentum changes by ``I ΔΩ`` at once), a jump of Ω̇ a step
    in the torque.

    Parameters
    ----------
    curve : quatcurve.Curve or callable
        One of our curves, a curve of :mod:`quatcurve.baselines`, or a callable ``f(t, order)``
        with scipy's ``RotationSpline`` interface (see :func:`from_callable`).
    at : array_like, optional
        The joints: strictly increasing times inside the domain (default the curve's interior
        break points).

    Returns
    -------
    ndarray, shape (joints, 5)
        One row per joint ``[t, |ΔΩ|, |ΔΩ̇|, max|Ω|, max|Ω̇|]`` (rad/s, rad/s²; the maxima of
        the two one-sided values, a scale for the jumps).

    Raises
    ------
    ValueError
        If `at` is not strictly increasing or leaves the domain (``at[i]``).

    See Also
    --------
    breakpoints : The joints and ends.
    summarize : The largest jumps with the energies.

    Examples
    --------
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
    """The times where a curve's pieces join, domain ends included.

    Parameters
    ----------
    curve : quatcurve.Curve or callable
        One of our curves, a curve of :mod:`quatcurve.baselines`, or a callable ``f(t, order)``
        with scipy's ``RotationSpline`` interface (see :func:`from_callable`).

    Returns
    -------
    ndarray, shape (pieces + 1,)
        Increasing times.

    Raises
    ------
    TypeError
        If `curve` is not a curve or a callable.

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve import dynamics
    >>> c = qc.PiecewiseSlerp([0, 1, 3], R.from_rotvec([[0, 0, 0], [0, 0, 1], [1, 0, 1]]))
    >>> dynamics.breakpoints(c).tolist()
    [0.0, 1.0, 3.0]
    """
    return _native.breakpoints(_native_of(curve))


class Summary(NamedTuple):
    """Energies, peaks, joint jumps and end-rate misses of one curve, as :func:`summarize` returns them.

    A named tuple. The energies and peaks see only the pieces between break points; the jumps
    say what happens at the joints: a jump ``ΔΩ`` of the angular velocity is an impulsive torque
    (the angular momentum ``I Ω`` changes by ``I ΔΩ`` at once), a jump of ``Ω̇`` a step in the
    torque. So piecewise slerp, with ``∫|Ω̇|² dt = 0``, shows its ``max_omega_jump`` and
    ``joint_impulse``.

    Parameters
    ----------
    acceleration_energy : float
        ``∫|Ω̇|² dt`` (rad²/s³).
    torque_energy : float
        ``∫|τ|² dt`` ((N·m)²·s).
    peak_acceleration : float
        ``max|Ω̇|`` (rad/s²).
    peak_torque : float
        ``max|τ|`` (N·m).
    max_omega_jump : float, optional
        ``max_j |ΔΩ_j|`` (rad/s) over the interior break points (0 without any;
        :func:`joint_jumps`).
    max_alpha_jump : float, optional
        ``max_j |ΔΩ̇_j|`` (rad/s²) likewise.
    joint_impulse : float, optional
        ``Σ_j |I ΔΩ_j|`` (N·m·s).
    start_rate_miss : float or None, optional
        ``|Ω(t_start) − start_rate|`` (rad/s, body frame) when a start rate was asked for, else
        ``None`` (a measure not taken, rather than a NaN that would flow into sums).
    end_rate_miss : float or None, optional
        ``|Ω(t_end) − end_rate|`` likewise.

    See Also
    --------
    summarize : Makes one.

    Examples
    --------
    >>> from quatcurve.dynamics import Summary
    >>> s = Summary(4.0, 36.0, 2.0, 6.0)
    >>> s.joint_impulse, s.end_rate_miss
    (0.0, None)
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
    """Every measure of :class:`Summary` for one curve, in one call.

    A callable (scipy's ``RotationSpline``) is wrapped once, so the measures share its values
    at the times they have in common.

    Parameters
    ----------
    curve : quatcurve.Curve or callable
        One of our curves, a curve of :mod:`quatcurve.baselines`, or a callable ``f(t, order)``
        with scipy's ``RotationSpline`` interface (see :func:`from_callable`).
    inertia : array_like, shape (3, 3) or (3,), optional
        The inertia tensor in the body frame (kg·m²), or its three principal moments; default
        the identity.
    start_rate, end_rate : array_like, shape (3,), optional
        The body angular velocities (rad/s) the curve was asked to have at its ends (for
        example a clamped spline's or a slew's), whose misses are reported.

    Returns
    -------
    Summary
        Energies, peaks, joint jumps and, when asked for, the end-rate misses.

    Raises
    ------
    ValueError
        If `inertia` is not (3, 3) or (3,), not finite or not symmetric (naming the index as passed:
        ``inertia[i]`` of the moments, ``inertia[i, j]`` of a tensor), `start_rate` or `end_rate` is
        not (3,) or not finite, or a measure overflows float range (naming ``inertia`` or
        ``curve``).
    TypeError
        If `curve` is not a curve or a callable.

    See Also
    --------
    acceleration_energy : The energy alone, with its error estimate.
    joint_jumps : The jumps at every joint.

    Examples
    --------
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
