"""Baselines: the recursive-slerp curves the paper compares against (not cumulative).

Same evaluation API as the cumulative curves (:class:`quatcurve.Curve`): ``c(t)``,
``c(t, order)``, ``angular_velocity``, ``angular_acceleration``, ``angular_jerk``,
``as_quat``, ``quat_derivative``, ``kinematics``, ``domain``. Their derivatives are exact
(order-3 Taylor arithmetic through the slerp recursion in the Rust core), not finite
differences. Formulas: DESIGN.md §5 and ``quatcurve::baselines`` in the Rust docs.

* :class:`SlerpBezier` — Shoemake's de Casteljau Bézier with slerp (any number of controls).
* :class:`ShoemakeSpline` — Shoemake's spline through keyframes (Bisect/Double control points,
  ``shortening`` default 1/3; optional end body rates ``start_rate``, ``end_rate``).
* :class:`Squad` — squad through keyframes (reflected phantom ends, or the end body rates
  ``start_rate``, ``end_rate``).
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
from ._convert import as_choice, as_count, as_flag, as_interval, as_keyframes, as_quats, as_real, as_times, as_vec3
from ._curve import EXTRAPOLATE, Curve

__all__ = ["SlerpBezier", "ShoemakeSpline", "Squad", "SchlagBSpline", "DEFAULT_SHORTENING"]

ArrayLike = Any

#: Default shortening of Shoemake's inner control points, ``a_n ← slerp(q_n, a_n, 1/3)``.
DEFAULT_SHORTENING = 1.0 / 3.0


def _options(extrapolate: Any, keep_signs: Any) -> dict:
    """The baselines' construction options (always the local form; the bindings check the names)."""
    return {"extrapolate": as_choice(extrapolate, "extrapolate", EXTRAPOLATE), "keep_signs": as_flag(keep_signs, "keep_signs")}


def _end_rates(start_rate: Any, end_rate: Any) -> dict:
    """``start_rate`` / ``end_rate``: ``None`` (the default end) or a body rate, shape (3,), rad/s."""
    return {name: None if w is None else as_vec3(w, name) for name, w in (("start_rate", start_rate), ("end_rate", end_rate))}


class SlerpBezier(Curve):
    """Shoemake's (1985) Bézier quaternion curve: de Casteljau with slerp over ``times``.

    Level r of the de Casteljau pyramid slerps neighbouring points of level r − 1 by
    ``u = (t − t0)/(t1 − t0)``; the last level is q(t). Starts at ``rotations[0]`` and ends at
    ``rotations[-1]``; about one axis it is the scalar Bézier curve (as :class:`quatcurve.Bezier`
    is), elsewhere the two differ. Not cumulative: no :meth:`~quatcurve.Curve.jacobian`.

    Parameters
    ----------
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n + 1, 4)
        The control rotations, at least 2: a ``Rotation`` or quaternions (scalar-last unless
        ``scalar_first``), finite and non-zero (normalised).
    times : (float, float), optional
        The interval ``(t0, t1)``, ``t0 < t1``; default ``(0, 1)``.
    extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
        What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
        the end orientation with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
        curve repeated with its period (see :class:`quatcurve.Curve`).
    scalar_first : bool, optional
        Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
    keep_signs : bool, optional
        Keep the quaternion signs as given. By default each rotation is sign-aligned with its
        predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).

    Raises
    ------
    ValueError
        If a quaternion is not finite or is zero, a shape or count is wrong, times are not finite
        or not increasing, or an option is not one of its choices; the message names the argument
        and the first offending index.
    TypeError
        If a flag is not a bool or a count is not an integer.

    See Also
    --------
    quatcurve.Bezier : The cumulative Bézier curve (paper eq. 10).

    Examples
    --------
    >>> import numpy as np, quatcurve as qc, quatcurve.baselines as qb
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qb.SlerpBezier(R.from_rotvec([[0, 0, 0], [0, 0, 0.4], [0, 0, 0.9], [0, 0, 1.2]]))
    >>> round(float(c(0.5).as_rotvec()[2]), 6)   # one axis: the scalar Bézier, (0+1.2+2.7+1.2)/8
    0.6375

    Off one axis it is another curve than the cumulative Bézier on the same controls:

    >>> keys = R.from_rotvec([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 1]])
    >>> bool(np.degrees((qb.SlerpBezier(keys)(0.5) * qc.Bezier(keys)(0.5).inv()).magnitude()) > 0.1)
    True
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
    """Shoemake's spline through keyframes: cubic slerp-Bézier segments between them.

    Segments ``(q_i, a_i, b_{i+1}, q_{i+1})`` with
    ``a_i = slerp(q_i, Bisect(Double(q_{i−1}, q_i), q_{i+1}), shortening)`` and
    ``b_i = Double(a_i, q_i)``; reflected phantom ends. C¹ at uniform times (the rate jumps at
    keyframes between unequal steps).

    ``start_rate`` / ``end_rate``: the end segment's inner control is set so that the curve
    leaves ``rotations[0]`` (reaches ``rotations[-1]``) at that rate. The cubic slerp Bézier
    ``(b_0, b_1, b_2, b_3)`` over a segment of length ``h`` has
    ``q'(t_0) = (3/h) b_0 log(b_0⁻¹ b_1)`` (S³ log; each de Casteljau level adds one
    ``log(b_0⁻¹ b_1)``), and ``q' = ½ q Ω``, so ``a_0 = q_0 exp(h_0 Ω_0/6)`` and
    ``b_n = q_n exp(−h_{n−1} Ω_n/6)`` — in rotation vectors
    ``q_0 · Rotation.from_rotvec(h_0 Ω_0/3)``.

    Parameters
    ----------
    times : array_like, shape (n,)
        Keyframe times, finite and strictly increasing, at least 2.
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
        The keyframe rotations, one per time: a ``Rotation`` or quaternions (scalar-last unless
        ``scalar_first``), finite and non-zero (normalised).
    shortening : float, optional
        The fraction ``s`` in (0, 1] of the way to Shoemake's bisected control point,
        ``a_n ← slerp(q_n, a_n, s)``; default :data:`DEFAULT_SHORTENING` (1/3).
    start_rate, end_rate : array_like, shape (3,), optional
        Body angular velocities Ω (rad/s, per unit of ``times``) to leave ``rotations[0]`` and
        reach ``rotations[-1]`` with; ``None`` (default): the reflected phantom ends.
    extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
        What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
        the end orientation with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
        curve repeated with its period (see :class:`quatcurve.Curve`).
    scalar_first : bool, optional
        Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
    keep_signs : bool, optional
        Keep the quaternion signs as given. By default each rotation is sign-aligned with its
        predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).

    Attributes
    ----------
    shortening : float
        The shortening used.

    Raises
    ------
    ValueError
        If a quaternion is not finite or is zero, a shape or count is wrong, times are not finite or
        not increasing, or an option is not one of its choices; the message names the argument and
        the first offending index. If ``shortening`` is not in (0, 1], or an end rate is too fast
        for its segment (``|h Ω|/6 ≥ π``: the inner control would be half a turn of S³ or more
        away).
    TypeError
        If a flag is not a bool or a count is not an integer.

    See Also
    --------
    quatcurve.HermiteSpline : A cumulative C¹ spline through keyframes.
    quatcurve.baselines.Squad : Shoemake's squad.

    Examples
    --------
    >>> import quatcurve.baselines as qb
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 1, 0.5]])
    >>> c = qb.ShoemakeSpline([0, 1, 2, 3], keys)
    >>> bool(c([0, 1, 2, 3]).approx_equal(keys).all())
    True
    >>> w = c.angular_velocity([1 - 1e-9, 1 + 1e-9])   # C¹ at uniform times ...
    >>> bool(abs(w[1] - w[0]).max() < 1e-6)
    True
    >>> w = qb.ShoemakeSpline([0, 1, 2.5, 3], keys).angular_velocity([1 - 1e-9, 1 + 1e-9])
    >>> bool(abs(w[1] - w[0]).max() > 0.05)   # ... not at uneven ones
    True

    End rates:

    >>> c = qb.ShoemakeSpline([0, 1, 2], keys[:3], start_rate=[0, 0, 0], end_rate=[0, 0.4, 0])
    >>> c.angular_velocity([0, 2]).round(12) + 0.0   # (+ 0.0: no signed zeros)
    array([[0. , 0. , 0. ],
           [0. , 0.4, 0. ]])
    """

    def __init__(
        self,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        shortening: float = DEFAULT_SHORTENING,
        *,
        start_rate: Any = None,
        end_rate: Any = None,
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        ts, q = as_keyframes(times, rotations, scalar_first)
        s = as_real(shortening, "shortening")
        opts = _options(extrapolate, keep_signs)
        rates = _end_rates(start_rate, end_rate)
        self.shortening = s
        super().__init__(_native.shoemake_spline(ts, q, s, **opts, **rates), (ts, q, s), {**opts, **rates})


class Squad(Curve):
    """Squad through keyframes (Shoemake): a spherical quadrangle blend on each segment.

    On ``[t_i, t_{i+1}]``, ``q(u) = slerp(slerp(q_i, q_{i+1}, u), slerp(s_i, s_{i+1}, u), 2u(1−u))``
    with inner points ``s_i`` from the neighbouring keyframes (reflected phantom ends), or from
    the end rates.

    ``start_rate`` / ``end_rate``: the end inner point is set so that the curve leaves
    ``rotations[0]`` (reaches ``rotations[-1]``) at that rate. At ``u = 0`` the blend
    ``2u(1−u)`` has slope 2, so ``q_0⁻¹ dq/du = L_0 + 2 log(q_0⁻¹ s_0)`` with
    ``L_0 = log(q_0⁻¹ q_1)`` (S³); with ``q' = ½ q Ω`` over a segment of length ``h_0`` that is
    ``s_0 = q_0 exp(h_0 Ω_0/4 − L_0/2)``, and at the end (slope −2)
    ``s_n = q_n exp(L_{n−1}/2 − h_{n−1} Ω_n/4)``.

    Parameters
    ----------
    times : array_like, shape (n,)
        Keyframe times, finite and strictly increasing, at least 2.
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
        The keyframe rotations, one per time: a ``Rotation`` or quaternions (scalar-last unless
        ``scalar_first``), finite and non-zero (normalised).
    start_rate, end_rate : array_like, shape (3,), optional
        Body angular velocities Ω (rad/s, per unit of ``times``) to leave ``rotations[0]`` and
        reach ``rotations[-1]`` with; ``None`` (default): the reflected phantom ends.
    extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
        What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
        the end orientation with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
        curve repeated with its period (see :class:`quatcurve.Curve`).
    scalar_first : bool, optional
        Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
    keep_signs : bool, optional
        Keep the quaternion signs as given. By default each rotation is sign-aligned with its
        predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).

    Raises
    ------
    ValueError
        If a quaternion is not finite or is zero, a shape or count is wrong, times are not finite or
        not increasing, or an option is not one of its choices; the message names the argument and
        the first offending index. If an end rate is too fast (the exponent above reaches π), naming
        it.
    TypeError
        If a flag is not a bool or a count is not an integer.

    See Also
    --------
    quatcurve.baselines.ShoemakeSpline : Shoemake's slerp-Bézier spline.

    Examples
    --------
    >>> import quatcurve.baselines as qb
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qb.Squad([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]]))
    >>> c.angular_velocity(0.5).round(9)   # keyframes on one geodesic: constant rate
    array([0., 0., 1.])
    >>> s = qb.Squad([0, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1]]), start_rate=[0.3, 0, 0], end_rate=[0, 0.2, 0.5])
    >>> s.angular_velocity([0, 2]).round(12)
    array([[0.3, 0. , 0. ],
           [0. , 0.2, 0.5]])
    """

    def __init__(
        self,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        *,
        start_rate: Any = None,
        end_rate: Any = None,
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        ts, q = as_keyframes(times, rotations, scalar_first)
        opts = _options(extrapolate, keep_signs)
        rates = _end_rates(start_rate, end_rate)
        super().__init__(_native.squad(ts, q, **opts, **rates), (ts, q), {**opts, **rates})


class SchlagBSpline(Curve):
    """Schlag's (1992) slerp de Boor cubic B-spline, uniform or on non-uniform times.

    Control rotation ``i`` at ``t0 + i·dt`` (uniform) or at ``times[i]`` (strictly increasing,
    one per rotation), with reflected phantom ends (starts at ``rotations[0]``, ends at
    ``rotations[-1]``). ``interpolate=True``: ``rotations`` are keyframes at those times and the
    control rotations are found by a fixed-point iteration (keyframe error ≤ ``tol`` rad).

    Non-uniform ``times`` use de Boor's non-uniform weights in Schlag's slerp recursion, knots
    ``τ_i`` at the times (reflected beyond the ends, ``τ_{−1} = 2τ_0 − τ_1``, ...): on
    ``[τ_i, τ_{i+1}]``,
    ``d_j^r = slerp(d_{j−1}^{r−1}, d_j^{r−1}, (t − τ_{j−2})/(τ_{j+2−r} − τ_{j−2}))``
    for ``r = 1, 2, 3``, ``d_j^0 = p_j`` and ``q(t) = d_{i+2}^3`` (uniform times: Schlag's
    ``(u+2)/3, …``; the Rust docs of ``quatcurve::baselines::SchlagBSpline`` spell it out).
    Times uniform to 1e-12 of the domain give the uniform curve exactly.

    Parameters
    ----------
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
        The control rotations, or the keyframes with ``interpolate=True``: a ``Rotation`` or
        quaternions (scalar-last unless ``scalar_first``), finite and non-zero (normalised).
    t0 : float, optional
        The time of rotation 0 with uniform times (default 0).
    dt : float, optional
        The uniform spacing (``> 0``), default 1. Give either ``times`` or ``t0``/``dt``.
    interpolate : bool, optional
        Treat ``rotations`` as keyframes to pass through (default False: control rotations).
    tol : float, optional
        The keyframe error to reach with ``interpolate=True`` (rad, ``> 0``), default 1e-12.
    max_iter : int, optional
        The most fixed-point iterations (default 500).
    extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
        What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
        the end orientation with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
        curve repeated with its period (see :class:`quatcurve.Curve`).
    scalar_first : bool, optional
        Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
    keep_signs : bool, optional
        Keep the quaternion signs as given. By default each rotation is sign-aligned with its
        predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).
    times : array_like, shape (n,), optional
        Non-uniform times, one per rotation, strictly increasing.

    Raises
    ------
    ValueError
        If a quaternion is not finite or is zero, a shape or count is wrong, times are not finite or
        not increasing, or an option is not one of its choices; the message names the argument and
        the first offending index. If ``times`` is given with ``t0``/``dt``, ``times`` has not one
        value per rotation, ``tol <= 0``, or the fixed-point iteration does not reach ``tol`` ("did
        not converge").
    TypeError
        If a flag is not a bool or a count is not an integer.

    See Also
    --------
    quatcurve.BSpline : The cumulative B-spline (paper §5.3).

    Examples
    --------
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
        except _native.ConvergenceError as e:
            raise _native.ConvergenceError(f"{e} (max_iter = {kw['max_iter']}, tol = {kw['tol']!r})") from None
        super().__init__(native, (q,), {**kw, **opts})
