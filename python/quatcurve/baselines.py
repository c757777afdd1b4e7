"""Baselines: the recursive-slerp curves the paper compares against (not cumulative).

Same evaluation API as the cumulative curves (:class:`quatcurve.Curve`): ``c(t)``,
``c(t, order)``, ``angular_velocity``, ``angular_acceleration``, ``angular_jerk``,
``as_quat``, ``quat_derivative``, ``kinematics``, ``domain``. Their derivatives are exact
(order-3 Taylor arithmetic through the slerp recursion in the Rust core), not finite
differences. Formulas: DESIGN.md §5 and ``quatcurve::baselines`` in the Rust docs.

* :class:`SlerpBezier` — Shoemake's de Casteljau Bézier with slerp (any number of controls).
* :class:`ShoemakeSpline` — Shoemake's spline through keyframes (Bisect/Double control points,
  ``shortening`` default 1/3).
* :class:`Squad` — squad through keyframes (reflected phantom ends).
* :class:`SchlagBSpline` — Schlag's slerp de Boor cubic B-spline (``interpolate=True``:
  through keyframes at ``t0 + i·dt`` or at ``times``, non-uniform knots).
* Piecewise slerp is :class:`quatcurve.PiecewiseSlerp` (it is cumulative already).

>>> import numpy as np, quatcurve.baselines as qb
>>> from scipy.spatial.transform import Rotation as R
>>> keys = R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 1, 0.5]])
>>> s = qb.Squad([0, 1, 2, 3], keys)
>>> bool(s(np.linspace(0, 3, 4)).approx_equal(keys).all())
True
>>> s.angular_acceleration([0.5, 1.5]).shape
(2, 3)
"""

from __future__ import annotations

from typing import Any, Sequence, Union

from scipy.spatial.transform import Rotation

from . import _native
from ._convert import as_choice, as_count, as_flag, as_interval, as_keyframes, as_quats, as_real, as_times
from ._curve import EXTRAPOLATE, Curve

__all__ = ["SlerpBezier", "ShoemakeSpline", "Squad", "SchlagBSpline", "DEFAULT_SHORTENING"]

ArrayLike = Any

#: Default shortening of Shoemake's inner control points, ``a_n ← slerp(q_n, a_n, 1/3)``.
DEFAULT_SHORTENING = 1.0 / 3.0


def _options(extrapolate: Any, keep_signs: Any) -> dict:
    """The baselines' construction options (always the local form; the bindings check the names)."""
    return {"extrapolate": as_choice(extrapolate, "extrapolate", EXTRAPOLATE), "keep_signs": as_flag(keep_signs, "keep_signs")}


class SlerpBezier(Curve):
    """Shoemake's (1985) Bézier quaternion curve: de Casteljau with slerp over ``times``.

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import quatcurve.baselines as qb
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qb.SlerpBezier(R.from_rotvec([[0, 0, 0], [0, 0, 0.4], [0, 0, 0.9], [0, 0, 1.2]]))
    >>> round(float(c(0.5).as_rotvec()[2]), 6)   # one axis: the scalar Bézier, (0+1.2+2.7+1.2)/8
    0.6375
    """

    def __init__(
        self,
        rotations: Union[Rotation, ArrayLike],
        times: Sequence[float] = (0.0, 1.0),
        *,
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        q = as_quats(rotations, "rotations", scalar_first)
        t0, t1 = as_interval(times, "times")
        opts = _options(extrapolate, keep_signs)
        super().__init__(_native.slerp_bezier(q, t0, t1, **opts), (q,), {"times": (t0, t1), **opts})


class ShoemakeSpline(Curve):
    """Shoemake's spline through keyframes: cubic slerp-Bézier segments ``(q_i, a_i, b_{i+1},
    q_{i+1})``, ``a_i = slerp(q_i, Bisect(Double(q_{i−1}, q_i), q_{i+1}), shortening)``,
    ``b_i = Double(a_i, q_i)``; reflected phantom ends. C¹ at uniform times.

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import quatcurve.baselines as qb
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0]])
    >>> bool(qb.ShoemakeSpline([0, 1, 2], keys)(1.0).approx_equal(keys[1]))
    True
    """

    def __init__(
        self,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        shortening: float = DEFAULT_SHORTENING,
        *,
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        ts, q = as_keyframes(times, rotations, scalar_first)
        s = as_real(shortening, "shortening")
        opts = _options(extrapolate, keep_signs)
        self.shortening = s
        super().__init__(_native.shoemake_spline(ts, q, s, **opts), (ts, q, s), opts)


class Squad(Curve):
    """Squad through keyframes: ``slerp(slerp(q_i, q_{i+1}, u), slerp(s_i, s_{i+1}, u), 2u(1−u))``.

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import quatcurve.baselines as qb
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qb.Squad([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]]))
    >>> c.angular_velocity(0.5).round(9)   # keyframes on one geodesic: constant rate
    array([0., 0., 1.])
    """

    def __init__(
        self,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        *,
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        ts, q = as_keyframes(times, rotations, scalar_first)
        opts = _options(extrapolate, keep_signs)
        super().__init__(_native.squad(ts, q, **opts), (ts, q), opts)


class SchlagBSpline(Curve):
    """Schlag's (1992) slerp de Boor cubic B-spline, control rotation ``i`` at ``t0 + i·dt``
    (uniform) or at ``times[i]`` (strictly increasing, one per rotation), with reflected phantom
    ends (starts at ``rotations[0]``, ends at ``rotations[-1]``). ``interpolate=True``:
    ``rotations`` are keyframes at those times and the control rotations are found by a
    fixed-point iteration (keyframe error ≤ ``tol`` rad).

    Non-uniform ``times`` use de Boor's non-uniform weights in Schlag's slerp recursion, knots
    ``τ_i`` at the times (reflected beyond the ends, ``τ_{−1} = 2τ_0 − τ_1``, ...): on
    ``[τ_i, τ_{i+1}]``, ``d_j^r = slerp(d_{j−1}^{r−1}, d_j^{r−1}, (t − τ_{j−2})/(τ_{j+2−r} − τ_{j−2}))``
    for ``r = 1, 2, 3``, ``d_j^0 = p_j`` and ``q(t) = d_{i+2}^3`` (uniform times: Schlag's
    ``(u+2)/3, …``; the Rust docs of ``quatcurve::baselines::SchlagBSpline`` spell it out).
    Times uniform to 1e-12 of the domain give the uniform curve exactly. Give either ``times``
    or ``t0``/``dt``.

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import quatcurve.baselines as qb
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 1, 0.5]])
    >>> c = qb.SchlagBSpline(keys, interpolate=True)
    >>> bool(c([0, 1, 2, 3]).approx_equal(keys, atol=1e-9).all())
    True
    >>> c = qb.SchlagBSpline(keys, times=[0, 0.2, 1.5, 2], interpolate=True)
    >>> bool(c([0, 0.2, 1.5, 2]).approx_equal(keys, atol=1e-9).all()), c.domain
    (True, (0.0, 2.0))
    """

    def __init__(
        self,
        rotations: Union[Rotation, ArrayLike],
        *,
        t0: float = 0.0,
        dt: float = 1.0,
        interpolate: bool = False,
        tol: float = 1e-12,
        max_iter: int = 500,
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
        times: Any = None,
    ) -> None:
        q = as_quats(rotations, "rotations", scalar_first)
        t0f, dtf = as_real(t0, "t0"), as_real(dt, "dt")
        if times is not None and (t0f, dtf) != (0.0, 1.0):
            raise ValueError("give either times or t0/dt, not both")
        ts = None if times is None else as_times(times, "times")
        opts = _options(extrapolate, keep_signs)
        kw = {"t0": t0f, "dt": dtf, "interpolate": as_flag(interpolate, "interpolate"),
              "tol": as_real(tol, "tol", 0.0, strict=True), "max_iter": as_count(max_iter, "max_iter"), "times": ts}
        try:
            native = _native.schlag_bspline(q, t0f, dtf, kw["interpolate"], kw["tol"], kw["max_iter"], times=ts, **opts)
        except ValueError as e:
            if "did not converge" not in str(e):
                raise
            raise ValueError(f"{e} (max_iter = {kw['max_iter']}, tol = {kw['tol']!r})") from None
        super().__init__(native, (q,), {**kw, **opts})
