"""Rigid motions (position curve in R³ + orientation curve over one domain) and sweep surfaces.

The position curves use the same cumulative bases as the quaternion curves
(``p = p_0 + Σ Δp_i B̃_i``): Bézier, Hermite, B-splines of any order and knots, the uniform
B-spline with reflected phantom ends (``p_{-1} = 2 p_0 − p_1`` for the cubic, the twin of the
quaternion default ``q_{-1} = q_0 q_1⁻¹ q_0``), and not-a-knot interpolation (scipy's
``make_interp_spline``), natural, clamped and periodic ends, and least squares with the smoothing
``λ ∫|p''|² dt``. A :class:`RigidMotion` joins any position curve with any orientation curve on the
same domain (``RigidMotion(position_curve, orientation_curve)``), or builds both halves on one
basis: through keyframe poses (:meth:`RigidMotion.interpolate`, the end conditions of
``BSpline.interpolate``), fitted to noisy poses on shared knots (:meth:`RigidMotion.fit`), or
from control poses. All numbers come from the Rust core.

Conventions: positions and linear rates are world frame (length, length/time, ...); angular rates
are physical (rad/s, ...) and body frame unless ``frame="world"``. A pose ``(p, R)`` maps a body
point ``x`` to ``p + R x``. Rotations are ``Rotation`` objects or ``(n, 4)`` quaternions,
scalar-last unless ``scalar_first=True``.

>>> import numpy as np, quatcurve as qc
>>> from scipy.spatial.transform import Rotation as R
>>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 1]],
...                            R.from_rotvec([[0, 0, 0], [0, 0, 0.5], [0, 0.5, 0.5], [0, 1, 1]]))
>>> m.domain
(0.0, 3.0)
>>> p, r = m.pose(3.0)
>>> p.round(12), r.as_rotvec().round(12) + 0.0
(array([3., 1., 1.]), array([0., 1., 1.]))
>>> m.transform_points(1.5, [[0, 0, 0], [1, 0, 0]]).shape
(2, 3)
>>> m.transform_points([0.5, 1.5, 2.5], [[0, 0, 0], [1, 0, 0]]).shape
(3, 2, 3)
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Tuple, Union

import numpy as np
from scipy.spatial.transform import Rotation

from . import _native
from ._convert import (
    as_choice,
    as_count,
    as_eval_times,
    as_flag,
    as_int,
    as_interval,
    as_order,
    as_points,
    as_quat1,
    as_quats,
    as_real,
    as_sorted,
    as_times,
    as_vec3,
    as_world,
    check_alloc,
    frozen,
    reindex_t_error,
)
from ._curve import _form_not_frame, _options

__all__ = ["PositionCurve", "RigidMotion", "MotionKinematics", "MotionFitReport", "sweep"]

ArrayLike = Any


class MotionKinematics(NamedTuple):
    """Pose and rates of a rigid motion at many times (``None`` beyond the order asked).

    The orientation fields are those of :class:`quatcurve.Kinematics`: ``q`` (quaternions
    ``t.shape + (4,)``), ``omega`` (rad/s), ``alpha`` (rad/s²), ``jerk`` (rad/s³), body frame
    unless ``frame="world"``. Then the position half, world frame: ``position`` (always given),
    ``velocity``, ``acceleration`` and ``linear_jerk`` (length/time^k), ``t.shape + (3,)``.
    """

    q: np.ndarray
    omega: Optional[np.ndarray] = None
    alpha: Optional[np.ndarray] = None
    jerk: Optional[np.ndarray] = None
    position: Optional[np.ndarray] = None
    velocity: Optional[np.ndarray] = None
    acceleration: Optional[np.ndarray] = None
    linear_jerk: Optional[np.ndarray] = None


def _eval_times(t: ArrayLike) -> Tuple[np.ndarray, Tuple[int, ...]]:
    """Evaluation times flattened (the native motion functions take 1-D times) and their shape."""
    arr, _ = as_eval_times(t, allow_empty=True)
    return arr.reshape(-1), arr.shape


def _run(method: Any, t: ArrayLike, *args: Any, width: int = 7) -> Tuple[Any, Tuple[int, ...]]:
    """``method(flat_t, *args)`` and the shape of ``t``; the core's ``t[i]`` becomes ``t[i, j]``
    for an N-d ``t``. ``width`` floats per time are about to be allocated (checked against the
    free memory first)."""
    given = isinstance(t, np.ndarray)
    if given:  # before _eval_times may copy t
        check_alloc(8 * (width + 1) * t.size, "t: {} values at each of {} times", width, t.size)
    flat, shape = _eval_times(t)
    if not given:
        check_alloc(8 * width * flat.size, "t: {} values at each of {} times", width, flat.size)
    try:
        return method(flat, *args), shape
    except ValueError as e:
        raise reindex_t_error(e, shape) from None


def _make(cls: type, fn: str, *args: Any, **kwargs: Any) -> Any:
    """``cls`` around ``_native.<fn>(*args, **kwargs)`` (the first item when it returns a tuple: the
    object and its solver's report), remembering the call for pickling."""
    out = getattr(_native, fn)(*args, **kwargs)
    return _wrap(cls, out[0] if isinstance(out, tuple) else out, fn, *args, **kwargs)


def _wrap(cls: type, native: Any, fn: str, *args: Any, **kwargs: Any) -> Any:
    """``cls`` around ``native``, which ``_native.<fn>(*args, **kwargs)`` rebuilds (pickling)."""
    obj = cls.__new__(cls)
    obj._native = native
    obj._recipe = (fn, frozen(args), frozen(kwargs))  # copies: the user may change their arrays later
    return obj


def _rebuild(cls: type, fn: str, args: tuple, kwargs: dict) -> Any:
    return _make(cls, fn, *args, **kwargs)


class _Picklable:
    _recipe: Tuple[str, tuple, dict]

    def __reduce__(self):
        if not hasattr(self, "_recipe"):
            raise TypeError(f"{type(self).__name__} built from a native object directly cannot be pickled")
        fn, args, kwargs = self._recipe
        return (_rebuild, (type(self), fn, args, kwargs))


def _points(points: ArrayLike, times: Optional[np.ndarray] = None) -> np.ndarray:
    """A position curve's ``points``: finite ``(n, 3)``, n >= 2, one per time of ``times`` when
    given (checked here: the core calls them positions)."""
    p = as_points(points, "points")
    if len(p) < 2:
        raise ValueError(f"points has {len(p)} elements, at least 2 are needed")
    if times is not None and len(times) != len(p):
        raise ValueError(f"points has {len(p)} elements, expected {len(times)} (one per time)")
    return p


def _motion_end(cond: Any, name: str) -> list:
    """One end of :meth:`RigidMotion.interpolate`: ``[(position kind, v), (orientation kind, ω)]``."""
    from ._bspline import _end

    zero = [0.0, 0.0, 0.0]
    if isinstance(cond, (tuple, list)) and len(cond) == 3 and isinstance(cond[0], str):
        if cond[0] != "clamped":
            raise ValueError(f"{name} must be 'natural', 'periodic', omega, ('clamped', omega) or "
                             f"('clamped', omega, velocity), got {cond!r:.60}")
        w, v = cond[1], cond[2]
        rot = ("natural", zero) if w is None else ("clamped", [float(x) for x in as_vec3(w, f"{name} angular velocity")])
        pos = ("natural", zero) if v is None else ("clamped", [float(x) for x in as_vec3(v, f"{name} velocity")])
        return [pos, rot]
    kind, w = _end(cond, name)
    return [(kind if kind != "clamped" else "natural", zero), (kind, w)]


class MotionFitReport(NamedTuple):
    """What :meth:`RigidMotion.fit` did: the orientation fit's report (``orientation``, a
    :class:`quatcurve.FitReport`, whose fields also read directly: ``report.converged``,
    ``report.rms_orientation``, ...), ``rms_position`` (weighted RMS position residual,
    ``sqrt(Σ w_s |p(t_s) − y_s|² / Σ w_s)``, length) and ``position_smoothing`` (the λ of the
    positions' ``∫|p''|² dt``)."""

    orientation: Any
    rms_position: float
    position_smoothing: float

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.orientation, name)


class PositionCurve(_Picklable):
    """A curve p(t) in R³ on a cumulative basis; ``c(t, order)`` gives ``t.shape + (3,)``.

    >>> import quatcurve as qc
    >>> c = qc.PositionCurve.cubic_hermite([0, 1], [[0, 0, 0], [1, 0, 0]], [[0, 1, 0], [0, 1, 0]])
    >>> c(1.0, 1).round(12)
    array([0., 1., 0.])
    """

    def __init__(self, native: "_native.NativePosition") -> None:
        self._native = native

    @classmethod
    def bspline(cls, points: ArrayLike, order: int = 4, knots: Optional[ArrayLike] = None,
                t0: float = 0.0, dt: float = 1.0) -> "PositionCurve":
        """B-spline of order ``order`` on ``knots`` (scipy's ``BSpline(knots, points, order-1)``);
        ``knots=None``: uniform, point ``i`` at ``t0 + i·dt``, phantom ends (starts at ``points[0]``,
        ends at ``points[-1]``)."""
        p = _points(points)
        if knots is None:
            return _make(cls, "position_bspline_uniform", p, as_count(order, "order"), as_real(t0, "t0"), as_real(dt, "dt"))
        order = as_count(order, "order")
        if len(p) < order:  # checked here: the core calls them rotations
            raise ValueError(f"points has {len(p)} elements, at least {order} are needed for order {order}")
        return _make(cls, "position_bspline_knots", p, order, as_times(knots, "knots"))

    @classmethod
    def bezier(cls, points: ArrayLike, times: Tuple[float, float] = (0.0, 1.0)) -> "PositionCurve":
        """Bézier curve of degree ``len(points) − 1`` over ``times``."""
        return _make(cls, "position_bezier", _points(points), *as_interval(times))

    @classmethod
    def hermite(cls, p_a: ArrayLike, p_b: ArrayLike, v_a: ArrayLike, v_b: ArrayLike,
                times: Tuple[float, float] = (0.0, 1.0)) -> "PositionCurve":
        """Cubic Hermite segment with end positions and velocities."""
        return cls.cubic_hermite(as_interval(times), [as_vec3(p_a, "p_a"), as_vec3(p_b, "p_b")],
                                 [as_vec3(v_a, "v_a"), as_vec3(v_b, "v_b")])

    @classmethod
    def cubic_hermite(cls, times: ArrayLike, points: ArrayLike, velocities: Optional[ArrayLike] = None) -> "PositionCurve":
        """Piecewise cubic Hermite (scipy's ``CubicHermiteSpline``), C¹; ``velocities=None``:
        three-point estimates (exact for quadratics; chord slopes at the ends)."""
        v = None if velocities is None else as_points(velocities, "velocities")
        ts = as_times(times, "times")
        return _make(cls, "position_cubic_hermite", ts, _points(points, ts), v)

    @classmethod
    def interpolate(cls, times: ArrayLike, points: ArrayLike, order: int = 4, ends: str = "not-a-knot",
                    velocities: Optional[Tuple[ArrayLike, ArrayLike]] = None) -> "PositionCurve":
        """Interpolating B-spline of order ``order`` through ``points`` at ``times``.

        ``ends="not-a-knot"``: scipy's ``make_interp_spline(times, points, order-1)``;
        ``"natural"``: zero acceleration at the ends (``bc_type="natural"`` for the cubic), knots at
        the keyframe times as the quaternion ``BSpline.interpolate``; ``"clamped"``: end
        ``velocities=(v_start, v_end)``; ``"periodic"`` (even orders; the last point the same as the
        first): closed, C^(order-2) across the seam, on the periodic ``BSpline.interpolate``'s knots
        (``bc_type="periodic"``).
        """
        va, vb = (None, None) if velocities is None else (as_vec3(velocities[0], "v_start"), as_vec3(velocities[1], "v_end"))
        ts = as_times(times, "times")
        return _make(cls, "position_interpolate", ts, _points(points, ts),
                     as_count(order, "order"), as_choice(ends, "ends", ("not-a-knot", "natural", "clamped", "periodic")), va, vb)

    @property
    def domain(self) -> Tuple[float, float]:
        """``(t_start, t_end)``."""
        return self._native.domain()

    def __call__(self, t: ArrayLike, order: int = 0) -> np.ndarray:
        """Position (order 0) or its ``order``-th time derivative, ``t.shape + (3,)``."""
        o = as_order(order)
        out, shape = _run(self._native.eval, t, o, width=3 * (min(o, 3) + 1))
        return out[o].reshape(shape + (3,))


class RigidMotion(_Picklable):
    """A rigid motion ``(p(t), q(t))``: a position curve and an orientation curve on one domain.

    ``RigidMotion(position_curve, orientation_curve)`` joins any :class:`PositionCurve` with any
    orientation curve of the package (a :class:`quatcurve.Curve`: ``Bezier``, ``Hermite``,
    ``BSpline`` and the results of its ``interpolate``, ``fit`` and ``minimum_energy``,
    ``PiecewiseSlerp``, ``HermiteSpline``, the baselines) whose domain is the same (to 1e-12
    relative; ``ValueError`` naming ``orientation_curve`` otherwise). The curves are shared, not
    copied (they are immutable); the motion pickles as the two curves. Or build both halves at once
    with :meth:`bspline`, :meth:`bezier`, :meth:`hermite`, :meth:`hermite_spline`,
    :meth:`interpolate` or :meth:`fit`. ``m(t)`` returns ``(positions, Rotation)``.

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> p = qc.PositionCurve.interpolate([0, 1, 2], [[0, 0, 0], [1, 0, 0], [1, 1, 0]], order=3)
    >>> q = qc.BSpline.interpolate([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1]]))
    >>> m = qc.RigidMotion(p, q)
    >>> m.pose(1.0)[0].round(12), m.orientation_curve is q
    (array([1., 0., 0.]), True)
    """

    def __init__(self, position_curve: PositionCurve, orientation_curve: Any) -> None:
        from ._curve import Curve

        if not isinstance(position_curve, PositionCurve):
            raise TypeError(f"position_curve must be a quatcurve.PositionCurve, got {type(position_curve).__name__}")
        if not isinstance(orientation_curve, Curve):
            raise TypeError(f"orientation_curve must be a quatcurve curve (Bezier, BSpline, ...), got "
                            f"{type(orientation_curve).__name__}")
        self._native = _native.motion_from_curves(position_curve._native, orientation_curve._native)
        self._parts = (position_curve, orientation_curve)

    def __reduce__(self):
        parts = getattr(self, "_parts", None)
        return (type(self), parts) if parts is not None else super().__reduce__()

    @property
    def position_curve(self) -> Optional[PositionCurve]:
        """The :class:`PositionCurve` this motion was built from (by ``RigidMotion(p, q)`` or
        :meth:`fit`); ``None`` for the other constructors, whose halves live in the native object."""
        parts = getattr(self, "_parts", None)
        return None if parts is None else parts[0]

    @property
    def orientation_curve(self) -> Any:
        """The orientation curve this motion was built from (see :attr:`position_curve`)."""
        parts = getattr(self, "_parts", None)
        return None if parts is None else parts[1]

    # -- constructors -------------------------------------------------------------------------
    @classmethod
    @_form_not_frame
    def bspline(cls, positions: ArrayLike, rotations: Any, order: int = 4, knots: Optional[ArrayLike] = None,
                t0: float = 0.0, dt: float = 1.0, form: str = "local", extrapolate: str = "raise",
                keep_signs: bool = False, scalar_first: bool = False) -> "RigidMotion":
        """B-spline motion with control poses ``(positions[i], rotations[i])`` on ``knots``;
        ``knots=None``: uniform, pose ``i`` at ``t0 + i·dt``, phantom ends so the motion starts at
        pose 0 and ends at pose n (both halves: ``p_{-1} = 2p_0 − p_1``, ``q_{-1} = q_0 q_1⁻¹ q_0``).

        ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
        ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).
        """
        p = as_points(positions, "positions")
        q = as_quats(rotations, "rotations", scalar_first)
        o = _options(form, extrapolate, keep_signs)
        if knots is None:
            return _make(cls, "motion_bspline_uniform", p, q, as_count(order, "order"), as_real(t0, "t0"), as_real(dt, "dt"),
                         **o)
        return _make(cls, "motion_bspline_knots", p, q, as_count(order, "order"), as_times(knots, "knots"), **o)

    @classmethod
    @_form_not_frame
    def bezier(cls, positions: ArrayLike, rotations: Any, times: Tuple[float, float] = (0.0, 1.0),
               form: str = "local", extrapolate: str = "raise", keep_signs: bool = False,
               scalar_first: bool = False) -> "RigidMotion":
        """Bézier motion of degree ``n`` (n + 1 control poses) over ``times``.

        ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
        ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).
        """
        return _make(cls, "motion_bezier", as_points(positions, "positions"), as_quats(rotations, "rotations", scalar_first),
                     *as_interval(times), **_options(form, extrapolate, keep_signs))

    @classmethod
    @_form_not_frame
    def hermite(cls, positions: ArrayLike, rotations: Any, velocities: ArrayLike, angular_velocities: ArrayLike,
                times: Tuple[float, float] = (0.0, 1.0), revolutions: int = 0, form: str = "local",
                extrapolate: str = "raise", keep_signs: bool = False, scalar_first: bool = False) -> "RigidMotion":
        """Hermite motion between two end states: ``positions``, ``velocities`` (world) and
        ``angular_velocities`` (body, rad/s) are ``(2, 3)``, ``rotations`` two rotations;
        ``revolutions`` extra whole turns of the orientation (paper §5.2).

        ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
        ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).
        """
        p = as_points(positions, "positions")
        v = as_points(velocities, "velocities")
        w = as_points(angular_velocities, "angular_velocities")
        q = as_quats(rotations, "rotations", scalar_first)
        for name, a in (("positions", p), ("velocities", v), ("angular_velocities", w), ("rotations", q)):
            if a.shape[0] != 2:
                raise ValueError(f"{name} must hold 2 rows (start, end), got {a.shape[0]}")
        for i in range(2):  # checked here: the core calls them q_a, q_b
            as_quat1(q[i], f"rotations[{i}]")
        revolutions = as_int(revolutions, "revolutions")
        if abs(revolutions) > 2**31 - 1:
            raise ValueError(f"revolutions = {revolutions} is too large")
        return _make(cls, "motion_hermite", p[0], p[1], v[0], v[1], q[0], q[1], w[0], w[1], *as_interval(times),
                     revolutions, **_options(form, extrapolate, keep_signs))

    @classmethod
    @_form_not_frame
    def hermite_spline(cls, times: ArrayLike, positions: ArrayLike, rotations: Any,
                       velocities: Optional[ArrayLike] = None, angular_velocities: Optional[ArrayLike] = None,
                       form: str = "local", extrapolate: str = "raise", keep_signs: bool = False,
                       scalar_first: bool = False) -> "RigidMotion":
        """Piecewise cubic Hermite motion through keyframe poses (C¹), both halves on one
        piecewise Hermite basis: linear ``velocities`` (world) and body ``angular_velocities``
        (rad/s) at every keyframe, ``(n, 3)`` each; ``None``: three-point estimates.

        ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
        ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).
        """
        v = None if velocities is None else as_points(velocities, "velocities")
        w = None if angular_velocities is None else as_points(angular_velocities, "angular_velocities")
        return _make(cls, "motion_hermite_spline", as_times(times, "times"), as_points(positions, "positions"),
                     as_quats(rotations, "rotations", scalar_first), v, w, **_options(form, extrapolate, keep_signs))

    @classmethod
    @_form_not_frame
    def interpolate(cls, times: ArrayLike, positions: ArrayLike, rotations: Any, order: int = 4,
                    start: Any = "natural", end: Any = "natural", *,
                    velocities: Optional[ArrayLike] = None, angular_velocities: Optional[ArrayLike] = None,
                    form: str = "local", extrapolate: str = "raise", keep_signs: bool = False,
                    scalar_first: bool = False, max_iterations: int = 50, tolerance: float = 1e-12,
                    return_info: bool = False) -> Any:
        """The B-spline motion of order ``order`` (3..6) through keyframe poses at ``times`` (paper
        Fig. 10): the interpolating B-spline in R³ and ``BSpline.interpolate`` in SO(3) on the same
        knots (``order``-fold ends, interior knots at the keyframe times for even orders, at their
        midpoints for odd ones), C^(order-2).

        End conditions ``start`` / ``end``, those of :meth:`quatcurve.BSpline.interpolate` for
        both halves:

        - ``"natural"`` (default): zero linear and angular acceleration (orders 5–6: and jerk);
        - ``"periodic"`` (both ends; even orders; the last keyframe pose the same as the first):
          a closed motion, positions, velocities, accelerations, Ω and Ω̇ equal at the seam;
        - ω (a 3-vector) or ``("clamped", ω)``: the body angular velocity (rad/s) at that end, the
          position half natural;
        - ``("clamped", ω, v)``: body angular velocity ω and linear velocity v (world frame,
          length/time); either may be ``None`` for a natural end of that half.

        ``velocities`` / ``angular_velocities``: the (start, end) linear / body angular velocities
        as ``(2, 3)`` arrays (the same as clamping both ends; not together with a rate given in
        ``start``/``end`` for the same half, nor with periodic ends).

        ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
        ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`; ``"wrap"`` suits
        periodic motions).

        ``max_iterations``, ``tolerance`` (rad) and ``return_info`` are the orientation solver's, as
        in :meth:`quatcurve.BSpline.interpolate` (the position half is a linear solve):
        ``return_info=True`` returns ``(motion, (iterations, max_keyframe_error))``.

        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> t = [0, 1, 2, 3]
        >>> p = [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [1, 0, 0]]
        >>> r = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 0], [0, 0, 0]])
        >>> m = qc.RigidMotion.interpolate(t, p, r, start="periodic", end="periodic")
        >>> k0, k3 = m.kinematics(0.0, 2), m.kinematics(3.0, 2)
        >>> bool(np.allclose(k0.velocity, k3.velocity) and np.allclose(k0.alpha, k3.alpha))
        True
        >>> m = qc.RigidMotion.interpolate(t, p, r, start=("clamped", [0, 0, 1], [0, 2, 0]))
        >>> m.velocity(0.0).round(12), m.angular_velocity(0.0).round(12)
        (array([0., 2., 0.]), array([0., 0., 1.]))
        """
        ends = [_motion_end(start, "start"), _motion_end(end, "end")]
        for arg, given, half in (("velocities", velocities, 0), ("angular_velocities", angular_velocities, 1)):
            if given is None:
                continue
            rates = as_points(given, arg)
            if rates.shape[0] != 2:
                raise ValueError(f"{arg} must have shape (2, 3) (start, end), got {rates.shape}")
            for e, name, rate in zip(ends, ("start", "end"), rates):
                if e[half][0] == "periodic":
                    raise ValueError(f"{arg}: not used with periodic ends")
                if e[half][0] == "clamped":
                    raise ValueError(f"{arg}: the {name} rate of this half is also given in {name}=; give it once")
                e[half] = ("clamped", [float(x) for x in rate])
        (sp, sv), (sr, sw) = ends[0]
        (ep, ev), (er, ew) = ends[1]
        from ._bspline import _iterations

        args = (as_times(times, "times"), as_points(positions, "positions"), as_quats(rotations, "rotations", scalar_first),
                as_count(order, "order"), sp, sv, sr, sw, ep, ev, er, ew, _iterations(max_iterations),
                as_real(tolerance, "tolerance", 0.0, strict=True))
        info = as_flag(return_info, "return_info")
        opts = _options(form, extrapolate, keep_signs)
        try:
            native, iterations, error = _native.motion_interpolate(*args, **opts)
        except ValueError as e:
            if "did not converge" not in str(e):
                raise
            raise ValueError(f"times, rotations: no interpolating motion found ({e}; max_iterations = {args[12]}, "
                             f"tolerance = {args[13]!r}); very uneven time steps or large turns between keyframes "
                             "make it hard") from None
        m = _wrap(cls, native, "motion_interpolate", *args, **opts)
        return (m, (iterations, error)) if info else m

    @classmethod
    def fit(cls, times: ArrayLike, positions: ArrayLike, rotations: Any, num_control: Optional[int] = None,
            dt: Optional[float] = None, order: int = 4, smoothing: Any = 0.0, weights: Optional[ArrayLike] = None, *,
            knots: Optional[ArrayLike] = None, position_smoothing: Optional[float] = None,
            scalar_first: bool = False, **orientation_options: Any) -> Tuple["RigidMotion", "MotionFitReport"]:
        """Least-squares motion through noisy pose samples: ``BSpline.fit`` for the orientations
        and, on the same knots, the linear least-squares B-spline for the positions.

        The positions minimise ``Σ w_s |p(t_s) − y_s|² + λ ∫|p''|² dt`` (the integral over the
        whole domain, exact) — the orientation fit's terms with the rotation residual replaced by
        the position residual, so ``smoothing`` λ has the same units (s³ with dimensionless
        weights). Knots: exactly one of ``num_control`` (clamped uniform knots over the sample
        times, as ``BSpline.fit``), ``dt`` (the same with knot spacing at most ``dt``:
        ``ceil((t_last − t_first)/dt)`` spans) or ``knots``. ``weights`` (one per sample) weight
        both halves. ``position_smoothing``: λ for the positions when it should differ from the
        orientations' (position and rotation noise are in different units); by default the
        orientations' ``smoothing`` — or, with ``smoothing="auto"``, the λ the orientation fit
        chose (``report.smoothing``).

        Every other keyword goes to :meth:`quatcurve.BSpline.fit` unchanged (``angular_velocities``,
        ``gyro_weight``, ``gyro_times``, ``estimate_gyro_bias``, ``loss``, ``loss_scale``,
        ``energy``, ``inertia``, ``max_iterations``, ``tolerance``, ``allow_unconverged``, ``form``,
        ``extrapolate``, ...); its errors (``ConvergenceError`` included) are raised as they are.
        Returns ``(motion, report)``: a :class:`MotionFitReport`, the orientation fit's report
        (its fields read through it: ``report.converged``, ``report.rms_orientation``, ...) plus
        ``rms_position`` (length, weighted RMS) and ``position_smoothing`` (the λ used). The
        motion's :attr:`orientation_curve` is the fitted ``BSpline``.

        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> t = np.linspace(0, 2, 200)
        >>> m, rep = qc.RigidMotion.fit(t, np.c_[t, t ** 2, 0 * t], R.from_rotvec(np.c_[np.sin(t), t, 0 * t]), num_control=8)
        >>> rep.converged, rep.rms_position < 1e-12, rep.rms_orientation < 1e-3
        (True, True, True)
        """
        from ._bspline import BSpline, _weights

        ts = as_times(times, "times")
        p = as_points(positions, "positions")
        if p.shape[0] != ts.shape[0]:
            raise ValueError(f"positions has {p.shape[0]} rows, expected {ts.shape[0]} (one per time)")
        if sum(x is not None for x in (num_control, dt, knots)) != 1:
            raise ValueError("give exactly one of num_control, dt and knots")
        o = as_count(order, "order")
        if dt is not None:
            step = as_real(dt, "dt", 0.0, strict=True)
            if ts.size < 2:
                raise ValueError(f"times has {ts.size} elements, at least 2 are needed")
            spans = max(1, int(np.ceil((float(ts[-1]) - float(ts[0])) / step * (1 - 1e-12))))
            if spans > 4 * ts.size + o:
                raise ValueError(f"dt = {step!r} gives {spans} knot spans for {ts.size} samples (at most 4 per sample)")
            num_control = spans + o - 1
        w = None if weights is None else _weights(weights, len(ts))
        curve, report = BSpline.fit(ts, rotations, knots=knots, num_control=num_control, weights=w, smoothing=smoothing,
                                    order=o, scalar_first=scalar_first, **orientation_options)[:2]
        if position_smoothing is not None:
            lam = as_real(position_smoothing, "position_smoothing", 0.0)
        elif isinstance(smoothing, str):  # "auto": the λ the orientation fit chose by GCV
            lam = float(report.smoothing)
        else:
            lam = as_real(smoothing, "smoothing", 0.0)
        kn, t0 = curve._kwargs["knots"], curve._kwargs.get("t0", 0.0)  # (knots measured from t0)
        native, ctrl, rms = _native.position_fit(ts, p, o, kn, w, lam, t0)
        position = _wrap(PositionCurve, native, "position_bspline_knots", ctrl, o, kn, t0)
        return cls(position, curve), MotionFitReport(report, float(rms), lam)

    # -- evaluation ---------------------------------------------------------------------------
    @property
    def domain(self) -> Tuple[float, float]:
        """``(t_start, t_end)``."""
        return self._native.domain()

    def __repr__(self) -> str:
        return f"RigidMotion(domain={self.domain})"

    def kinematics(self, t: ArrayLike, order: int = 2, frame: str = "body",
                   scalar_first: bool = False) -> MotionKinematics:
        """Pose and rates up to ``order`` (0..3) in one pass: a :class:`MotionKinematics` with the
        fields of :class:`quatcurve.Kinematics` (``q``, ``omega``, ``alpha``, ``jerk``) plus
        ``position``, ``velocity``, ``acceleration``, ``linear_jerk`` (``None`` beyond ``order``).

        >>> import quatcurve as qc
        >>> m = qc.RigidMotion.bezier([[0, 0, 0], [1, 0, 0]], [[0, 0, 0, 1], [0, 0, 1, 1]])
        >>> k = m.kinematics([0.0, 1.0], order=1)
        >>> k.velocity[0], k.omega[0].round(12), k.alpha is None
        (array([1., 0., 0.]), array([0.        , 0.        , 1.57079633]), True)
        """
        o = as_order(order)
        scalar_first = as_flag(scalar_first, "scalar_first")
        parts, shape = _run(self._native.kinematics, t, o, as_world(frame), width=7 + 6 * min(o, 3))
        out = [a.reshape(shape + a.shape[1:]) for a in parts]
        if scalar_first:
            out[1] = out[1][..., [3, 0, 1, 2]]
        lin, ang = out[2::2] + [None] * (3 - o), out[3::2] + [None] * (3 - o)
        return MotionKinematics(out[1], *ang, out[0], *lin)

    def pose(self, t: ArrayLike) -> Tuple[np.ndarray, Rotation]:
        """Positions ``t.shape + (3,)`` and orientations (a ``Rotation``) at ``t``."""
        k = self.kinematics(t, 0)
        return k.position, Rotation.from_quat(k.q)

    __call__ = pose

    def position(self, t: ArrayLike) -> np.ndarray:
        """Positions ``t.shape + (3,)``."""
        return self.kinematics(t, 0).position

    def as_quat(self, t: ArrayLike, scalar_first: bool = False) -> np.ndarray:
        """Orientation quaternions ``t.shape + (4,)`` (continuous in t, not sign-canonicalised)."""
        return self.kinematics(t, 0, scalar_first=scalar_first).q

    def velocity(self, t: ArrayLike) -> np.ndarray:
        """Linear velocity (world frame), ``t.shape + (3,)``."""
        return self.kinematics(t, 1).velocity

    def acceleration(self, t: ArrayLike) -> np.ndarray:
        """Linear acceleration (world frame), ``t.shape + (3,)``."""
        return self.kinematics(t, 2).acceleration

    def angular_velocity(self, t: ArrayLike, frame: str = "body") -> np.ndarray:
        """Angular velocity (rad/s), body frame unless ``frame="world"``."""
        return self.kinematics(t, 1, frame).omega

    def angular_acceleration(self, t: ArrayLike, frame: str = "body") -> np.ndarray:
        """Angular acceleration (rad/s²), body frame unless ``frame="world"``."""
        return self.kinematics(t, 2, frame).alpha

    def transform_points(self, t: ArrayLike, points: ArrayLike) -> np.ndarray:
        """World positions ``p(t) + R(t) x`` of body points ``points`` (n, 3): ``(n, 3)`` for a
        scalar ``t``, ``t.shape + (n, 3)`` otherwise."""
        pts = as_points(points, "points")
        flat, shape = _eval_times(t)
        check_alloc(24 * flat.size * len(pts), "{} points at each of {} times", len(pts), flat.size)
        out = np.stack([self._native.transform_points(float(ti), pts) for ti in flat]) if flat.size else \
            np.zeros((0,) + pts.shape)
        return out.reshape(shape + pts.shape)

    def transform_frame(self, t: float, position: ArrayLike, rotation: Any) -> Tuple[np.ndarray, Rotation]:
        """World pose at time ``t`` of a frame fixed in the body at ``(position, rotation)``."""
        t = as_real(t, "t")
        p = self.transform_points(t, as_vec3(position, "position")[None, :])[0]
        if isinstance(rotation, Rotation) and not rotation.single:
            raise ValueError(f"rotation must be a single rotation, got {len(rotation)}")
        r = rotation if isinstance(rotation, Rotation) else Rotation.from_quat(as_quats([rotation], "rotation")[0])
        return p, self.pose(t)[1] * r

    def sample(self, samples: Union[int, ArrayLike] = 100) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(times, positions (m, 3), quats (m, 4) scalar-last)`` at ``samples`` equally spaced
        times over the domain (or at the given times)."""
        t = _sample_times(self.domain, samples)
        k = self.kinematics(t, 0)
        return t, k.position, k.q


def _sample_times(domain: Tuple[float, float], samples: Union[int, ArrayLike], width: int = 7) -> np.ndarray:
    """``samples`` equally spaced times over ``domain`` (a count >= 2: ``width`` floats per time
    will be allocated, checked first), or the given times (finite, strictly increasing)."""
    if np.ndim(samples) == 0:
        if not isinstance(samples, (int, np.integer)) or isinstance(samples, (bool, np.bool_)) or samples < 2:
            raise ValueError(f"samples must be an integer >= 2 or an array of times, got {samples!r:.40}")
        n = as_count(samples, "samples")
        check_alloc(8 * (width + 1) * n, f"samples = {n}")
        t = np.linspace(domain[0], domain[1], n)
        t[-1] = domain[1]
        return t
    return as_sorted(samples, "samples")


def sweep(motion: RigidMotion, profile: ArrayLike, samples: Union[int, ArrayLike] = 64, closed: bool = True,
          caps: bool = False, plane: Optional[Tuple[ArrayLike, ArrayLike]] = None) -> Tuple[np.ndarray, np.ndarray]:
    """Sweeps the 2-D ``profile`` (m, 2) along ``motion`` → ``(vertices (s·m, 3), faces (F, 3) int64)``.

    Profile point ``(a, b)`` is the body point ``a·u + b·v`` (``plane=(u, v)``, default body x and
    y). Vertex ``i·m + j`` is profile point ``j`` at sample ``i``; the quad between samples i, i+1
    and points j, j+1 gives triangles ``[(i,j), (i,j+1), (i+1,j+1)]`` and ``[(i,j), (i+1,j+1), (i+1,j)]``,
    so a counter-clockwise profile moving along ``+R(u × v)`` has outward normals. ``closed``
    (default) wraps the profile into a tube (do not repeat the first point): every edge is shared by
    two faces in opposite directions except the two end loops, Euler characteristic 0; ``caps``
    triangulates the end loops (ear clipping) into a closed, consistently oriented surface with
    Euler characteristic 2. ``samples``: a count of equally spaced times or the times themselves.
    """
    if not isinstance(motion, RigidMotion):
        raise TypeError(f"motion must be a RigidMotion, got {type(motion).__name__}")
    prof = as_points(profile, "profile", 2)
    closed, caps = as_flag(closed, "closed"), as_flag(caps, "caps")
    u, v = (None, None) if plane is None else _plane(plane)
    j = _repeated(prof, closed)
    if j is not None:
        raise ValueError(f"profile[{j}] repeats profile[{(j - 1) % len(prof)}] (a zero-width strip of faces)")
    if (closed or caps) and len(prof) >= 3 and _collinear(prof):
        raise ValueError("profile: all points lie on one line, so the closed tube has no area (give closed=False "
                         "for a ribbon)")
    if np.ndim(samples) == 0:
        n = as_count(samples, "samples") if isinstance(samples, (int, np.integer)) else 0
        check_alloc(_SWEEP_BYTES_PER_VERTEX * n * len(prof), f"sweep with samples = {n} and {len(prof)} profile points")
    t = _sample_times(motion.domain, samples)
    check_alloc(_SWEEP_BYTES_PER_VERTEX * len(t) * len(prof), f"sweep at {len(t)} samples of {len(prof)} profile points")
    verts, faces = _native.sweep(motion._native, prof, t, closed, caps, u, v)
    bad = ~np.isfinite(verts).all(axis=1)
    if bad.any():
        i, j = divmod(int(np.argmax(bad)), len(prof))
        raise ValueError(f"the swept vertex of profile[{j}] at samples[{i}] (t = {t[i]!r}) is not finite: "
                         "profile or positions too large")
    return verts, faces


#: Peak bytes the native sweep needs per vertex (vertices, two triangles of int64, scratch), measured.
_SWEEP_BYTES_PER_VERTEX = 128


def _plane(plane: Any) -> Tuple[np.ndarray, np.ndarray]:
    """The profile plane ``(u, v)``: two finite, non-zero, non-parallel 3-vectors."""
    if isinstance(plane, (str, bytes)) or not hasattr(plane, "__len__") or len(plane) != 2:
        raise ValueError("plane must be a pair (u, v) of 3-vectors")
    u, v = as_vec3(plane[0], "plane[0]"), as_vec3(plane[1], "plane[1]")
    with np.errstate(over="ignore"):
        nu, nv = float(np.linalg.norm(u)), float(np.linalg.norm(v))
    if not (np.isfinite(nu) and np.isfinite(nv)):
        raise ValueError("plane: u or v is too large (its length overflows)")
    if nu == 0.0 or nv == 0.0 or np.linalg.norm(np.cross(u / nu, v / nv)) <= 1e-9:
        raise ValueError("plane: u and v are zero or parallel, so the profile plane is degenerate")
    return u, v


def _repeated(points: np.ndarray, closed: bool) -> Optional[int]:
    """The first profile index equal to its predecessor (cyclically when ``closed``), or ``None``."""
    same = (points[1:] == points[:-1]).all(axis=1)
    if same.any():
        return int(np.argmax(same)) + 1
    return 0 if closed and len(points) > 1 and (points[0] == points[-1]).all() else None


def _collinear(points: np.ndarray) -> bool:
    """Whether 2-D ``points`` all lie on one line (or one point), to 1e-12 of their spread."""
    scale = np.abs(points).max()
    if scale == 0.0:
        return True
    d = points / scale - points[0] / scale  # scaled first: a 1e308 profile would overflow
    sv = np.linalg.svd(d, compute_uv=False)
    return bool(sv[0] == 0.0 or sv[1] <= 1e-12 * sv[0])
