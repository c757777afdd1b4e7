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
    rename_t_error,
)
from ._curve import _form_not_frame, _options

__all__ = ["PositionCurve", "RigidMotion", "MotionKinematics", "MotionFitReport", "sweep"]

ArrayLike = Any


class MotionKinematics(NamedTuple):
    """Pose and rates of a rigid motion at many times (``None`` beyond the order asked).

    Returned by :meth:`quatcurve.RigidMotion.kinematics`. The orientation fields come first and
    are those of :class:`quatcurve.Kinematics`; then the position half, world frame.

    Parameters
    ----------
    q : ndarray
        Orientation quaternions, ``t.shape + (4,)``, scalar-last unless ``scalar_first=True``.
    omega : ndarray or None
        Angular velocity Ω (rad/s), ``t.shape + (3,)``, body frame unless ``frame="world"``.
    alpha : ndarray or None
        Angular acceleration Ω̇ (rad/s²), ``t.shape + (3,)``.
    jerk : ndarray or None
        Angular jerk Ω̈ (rad/s³), ``t.shape + (3,)``.
    position : ndarray
        Positions p(t), world frame (length), ``t.shape + (3,)``; always given.
    velocity : ndarray or None
        Linear velocity p′(t), world frame (length/time), ``t.shape + (3,)``.
    acceleration : ndarray or None
        Linear acceleration p″(t) (length/time²), ``t.shape + (3,)``.
    linear_jerk : ndarray or None
        Linear jerk, the third derivative of p(t) (length/time³), ``t.shape + (3,)``.

    See Also
    --------
    quatcurve.RigidMotion.kinematics : What returns it.

    Examples
    --------
    A motion along x at 1 length/s turning a quarter turn about z in 1 s:

    >>> import quatcurve as qc
    >>> m = qc.RigidMotion.bezier([[0, 0, 0], [1, 0, 0]], [[0, 0, 0, 1], [0, 0, 1, 1]])
    >>> k = m.kinematics(0.5, order=1)
    >>> k.position, k.velocity, k.omega.round(8), k.alpha is None
    (array([0.5, 0. , 0. ]), array([1., 0., 0.]), array([0.        , 0.        , 1.57079633]), True)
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
    arr, _ = as_eval_times(t)  # an empty t is refused, as by every Curve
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
    """What :meth:`quatcurve.RigidMotion.fit` did: the orientation fit's report and the positions'.

    A named tuple. The orientation fit's fields also read directly through it
    (``report.converged``, ``report.rms_orientation``, ``report.smoothing``, ...: those of
    :class:`quatcurve.FitReport`).

    Parameters
    ----------
    orientation : FitReport
        The orientation fit's :class:`quatcurve.FitReport`.
    rms_position : float
        The weighted RMS position residual, ``sqrt(Σ w_s |p(t_s) − y_s|² / Σ w_s)`` (length).
    position_smoothing : float
        The λ of the positions' ``∫|p''|² dt`` (s³ with dimensionless weights).

    See Also
    --------
    quatcurve.RigidMotion.fit : What returns it.

    Examples
    --------
    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> t = np.linspace(0, 2, 100)
    >>> r = R.from_rotvec(np.c_[t, 0 * t, 0 * t])
    >>> m, rep = qc.RigidMotion.fit(t, np.c_[t, t ** 2, 0 * t], r, num_control=6)
    >>> bool(rep.rms_position < 1e-12), rep.position_smoothing, rep.converged   # a cubic holds t²
    (True, 0.0, True)
    >>> rep.orientation.iterations == rep.iterations
    True
    """

    orientation: Any
    rms_position: float
    position_smoothing: float

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.orientation, name)


class PositionCurve(_Picklable):
    """A curve p(t) in R³ on the same cumulative bases as the quaternion curves.

    ``p(t) = p_0 + Σ Δp_i B̃_i(t)`` (``Δp_i = p_i − p_{i−1}``): Bézier, Hermite, B-splines of any
    order and knots (the uniform B-spline with reflected phantom ends, ``p_{−1} = 2 p_0 − p_1``
    for the cubic, the twin of the quaternion default ``q_{−1} = q_0 q_1⁻¹ q_0``), piecewise
    cubic Hermite, and interpolation. ``c(t, order)`` gives positions (world frame, length) or
    their time derivatives. The position half of a :class:`quatcurve.RigidMotion`.

    Not built directly: use :meth:`bspline`, :meth:`bezier`, :meth:`hermite`,
    :meth:`cubic_hermite` or :meth:`interpolate`.

    Parameters
    ----------
    native : NativePosition
        The position curve built by the Rust core (the constructors make it).

    See Also
    --------
    quatcurve.RigidMotion : A position curve and an orientation curve on one domain.

    Examples
    --------
    >>> import quatcurve as qc
    >>> c = qc.PositionCurve.cubic_hermite([0, 1], [[0, 0, 0], [1, 0, 0]], [[0, 1, 0], [0, 1, 0]])
    >>> c.domain
    (0.0, 1.0)
    >>> c(1.0, 1).round(12)   # the velocity asked for at t = 1
    array([0., 1., 0.])
    """

    def __init__(self, native: "_native.NativePosition") -> None:
        self._native = native

    @classmethod
    def bspline(cls, points: ArrayLike, order: int = 4, knots: Optional[ArrayLike] = None,
                t0: float = 0.0, dt: float = 1.0) -> "PositionCurve":
        """Build the B-spline of ``order`` on control points ``points``.

        With ``knots``, scipy's ``BSpline(knots, points, order - 1)``; ``knots=None``: uniform,
        point ``i`` at ``t0 + i·dt``, phantom ends so the curve starts at ``points[0]`` and ends
        at ``points[-1]``.

        Parameters
        ----------
        points : array_like, shape (n, 3)
            Control points (finite), at least 2 (at least ``order`` with ``knots``).
        order : int, optional
            The order k (degree k − 1), default 4 (cubic).
        knots : array_like, shape (n + order,), optional
            Non-decreasing knots; ``None`` (default) for uniform ones.
        t0 : float, optional
            The time of point 0 with uniform knots (default 0).
        dt : float, optional
            The uniform knot spacing (``> 0``), default 1.

        Returns
        -------
        PositionCurve
            The curve; domain ``[t0, t0 + (n − 1)·dt]`` for uniform knots,
            ``[knots[order − 1], knots[n]]`` otherwise.

        Raises
        ------
        ValueError
            If ``points`` is not ``(n, 3)`` or not finite (naming the row), has too few points,
            ``knots`` has not ``n + order`` values or decreases, ``order`` is out of range, or
            ``dt`` is not positive.
        TypeError
            If ``order`` is not an integer.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> from scipy.interpolate import BSpline
        >>> pts = [[0, 0, 0], [1, 2, 0], [2, 2, 1], [3, 0, 1], [4, 1, 0]]
        >>> knots = [0, 0, 0, 0, 1, 2, 2, 2, 2]
        >>> c = qc.PositionCurve.bspline(pts, knots=knots)
        >>> t = np.linspace(0, 2, 5)
        >>> bool(np.allclose(c(t), BSpline(np.array(knots, float), np.array(pts, float), 3)(t)))
        True
        >>> qc.PositionCurve.bspline(pts, dt=0.5).domain   # uniform: through the end points
        (0.0, 2.0)
        """
        p = _points(points)
        if knots is None:
            return _make(cls, "position_bspline_uniform", p, as_count(order, "order"), as_real(t0, "t0"), as_real(dt, "dt"))
        order = as_count(order, "order")
        if len(p) < order:  # checked here: the core calls them rotations
            raise ValueError(f"points has {len(p)} elements, at least {order} are needed for order {order}")
        return _make(cls, "position_bspline_knots", p, order, as_times(knots, "knots"))

    @classmethod
    def bezier(cls, points: ArrayLike, times: Tuple[float, float] = (0.0, 1.0)) -> "PositionCurve":
        """Build the Bézier curve of degree ``len(points) − 1`` over ``times``.

        Parameters
        ----------
        points : array_like, shape (n + 1, 3)
            Control points (finite), at least 2.
        times : (float, float), optional
            The interval ``(t0, t1)``, ``t0 < t1``; default ``(0, 1)``.

        Returns
        -------
        PositionCurve
            The curve, from ``points[0]`` at ``t0`` to ``points[-1]`` at ``t1``.

        Raises
        ------
        ValueError
            If ``points`` is not ``(n, 3)``, not finite or has fewer than 2 points, or
            ``times`` is not two increasing finite times.

        Examples
        --------
        A quadratic: at the middle, ``(p_0 + 2 p_1 + p_2)/4``; at the start, velocity
        ``2 (p_1 − p_0)/(t1 − t0)``:

        >>> import quatcurve as qc
        >>> c = qc.PositionCurve.bezier([[0, 0, 0], [2, 2, 0], [4, 0, 0]], times=(0, 2))
        >>> c(1.0), c(0.0, 1)
        (array([2., 1., 0.]), array([2., 2., 0.]))
        """
        return _make(cls, "position_bezier", _points(points), *as_interval(times))

    @classmethod
    def hermite(cls, p_a: ArrayLike, p_b: ArrayLike, v_a: ArrayLike, v_b: ArrayLike,
                times: Tuple[float, float] = (0.0, 1.0)) -> "PositionCurve":
        """Build the cubic Hermite segment with given end positions and velocities.

        Parameters
        ----------
        p_a, p_b : array_like, shape (3,)
            The positions at ``times[0]`` and ``times[1]`` (world frame, length).
        v_a, v_b : array_like, shape (3,)
            The velocities there (length per time unit).
        times : (float, float), optional
            The interval ``(t0, t1)``, ``t0 < t1``; default ``(0, 1)``.

        Returns
        -------
        PositionCurve
            The cubic segment.

        Raises
        ------
        ValueError
            If a point or velocity is not a finite 3-vector (naming it), or ``times`` is not two
            increasing finite times.

        See Also
        --------
        quatcurve.Hermite : The orientation twin.

        Examples
        --------
        >>> import quatcurve as qc
        >>> c = qc.PositionCurve.hermite([0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0], times=(0, 2))
        >>> c([0.0, 2.0], 1)
        array([[0., 1., 0.],
               [0., 1., 0.]])
        """
        return cls.cubic_hermite(as_interval(times), [as_vec3(p_a, "p_a"), as_vec3(p_b, "p_b")],
                                 [as_vec3(v_a, "v_a"), as_vec3(v_b, "v_b")])

    @classmethod
    def cubic_hermite(cls, times: ArrayLike, points: ArrayLike, velocities: Optional[ArrayLike] = None) -> "PositionCurve":
        """Build the piecewise cubic Hermite curve through points (scipy's ``CubicHermiteSpline``), C¹.

        Parameters
        ----------
        times : array_like, shape (n,)
            Knot times, finite and strictly increasing, at least 2.
        points : array_like, shape (n, 3)
            The positions at ``times`` (finite).
        velocities : array_like, shape (n, 3), optional
            The velocities at ``times``; ``None`` (default): three-point estimates (exact for
            quadratics at the interior points; chord slopes at the ends).

        Returns
        -------
        PositionCurve
            The curve, on ``[times[0], times[-1]]``.

        Raises
        ------
        ValueError
            If ``times`` is not increasing or finite, ``points`` or ``velocities`` has the wrong
            shape or count or is not finite (naming the row).

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> t = np.array([0.0, 1.0, 2.5, 3.0])
        >>> c = qc.PositionCurve.cubic_hermite(t, np.c_[t ** 2, 0 * t, 0 * t])
        >>> c(t, 1)[:, 0]   # the estimates: 2t inside, chord slopes at the ends
        array([1. , 2. , 5. , 5.5])
        """
        v = None if velocities is None else as_points(velocities, "velocities")
        ts = as_times(times, "times")
        return _make(cls, "position_cubic_hermite", ts, _points(points, ts), v)

    @classmethod
    def interpolate(cls, times: ArrayLike, points: ArrayLike, order: int = 4, ends: str = "not-a-knot",
                    velocities: Optional[Tuple[ArrayLike, ArrayLike]] = None) -> "PositionCurve":
        """Build the interpolating B-spline of ``order`` through ``points`` at ``times``.

        Parameters
        ----------
        times : array_like, shape (n,)
            Times, finite and strictly increasing (at least ``order`` for not-a-knot ends).
        points : array_like, shape (n, 3)
            The positions at ``times`` (finite).
        order : int, optional
            The order (degree + 1), default 4 (cubic).
        ends : {'not-a-knot', 'natural', 'clamped', 'periodic'}, optional
            ``'not-a-knot'`` (default): scipy's ``make_interp_spline(times, points, order - 1)``;
            ``'natural'``: zero acceleration at the ends (``bc_type="natural"`` for the cubic),
            knots at the keyframe times as the quaternion :meth:`quatcurve.BSpline.interpolate`;
            ``'clamped'``: the end ``velocities``; ``'periodic'`` (even orders; the last point
            the same as the first): closed, C^(order−2) across the seam, on the periodic
            :meth:`quatcurve.BSpline.interpolate`'s knots (``bc_type="periodic"``).
        velocities : array_like, shape (2, 3), optional
            ``(v_start, v_end)``, the end velocities (length per time unit), required with
            ``ends='clamped'`` and refused with the other ends.

        Returns
        -------
        PositionCurve
            The interpolating curve, on ``[times[0], times[-1]]``.

        Raises
        ------
        ValueError
            If ``times`` or ``points`` are bad (naming the argument and index), there are too
            few for ``order``, ``ends`` is not one of its choices, ``'clamped'`` has no
            ``velocities`` or ``velocities`` is not (2, 3) or not finite (``velocities[i]``),
            ``velocities`` is given with other ends than ``'clamped'``, or ``'periodic'`` has
            an odd order or a last point not the first.
        TypeError
            If ``order`` is not an integer.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> from scipy.interpolate import make_interp_spline
        >>> t = np.array([0, 1, 2.5, 3, 4.2])
        >>> p = np.c_[np.sin(t), np.cos(t), t]
        >>> c = qc.PositionCurve.interpolate(t, p)
        >>> tt = np.linspace(0, 4.2, 9)
        >>> bool(np.allclose(c(tt), make_interp_spline(t, p, 3)(tt)))
        True
        >>> c = qc.PositionCurve.interpolate(t, p, ends="clamped", velocities=([1, 0, 0], [0, 0, 1]))
        >>> c(4.2, 1).round(12) + 0.0
        array([0., 0., 1.])
        """
        ends = as_choice(ends, "ends", ("not-a-knot", "natural", "clamped", "periodic"))
        va = vb = None
        if ends == "clamped":
            if velocities is None:
                raise ValueError("velocities: ends='clamped' needs the end velocities velocities=(v_start, v_end)")
            v = as_points(velocities, "velocities")
            if v.shape[0] != 2:
                raise ValueError(f"velocities must have shape (2, 3) (v_start, v_end), got {v.shape}")
            va, vb = v[0], v[1]
        elif velocities is not None:  # never silently ignored
            raise ValueError(f"velocities: only used with ends='clamped', got ends={ends!r}")
        ts = as_times(times, "times")
        return _make(cls, "position_interpolate", ts, _points(points, ts), as_count(order, "order"), ends, va, vb)

    @property
    def domain(self) -> Tuple[float, float]:
        """``(t_start, t_end)``, the times the curve is defined on.

        Examples
        --------
        >>> import quatcurve as qc
        >>> qc.PositionCurve.bezier([[0, 0, 0], [1, 0, 0]], times=(2, 5)).domain
        (2.0, 5.0)
        """
        return self._native.domain()

    def __call__(self, t: ArrayLike, order: int = 0) -> np.ndarray:
        """Evaluate the position (``order=0``) or its ``order``-th time derivative.

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).
        order : int, optional
            0 (default) position, 1 velocity, 2 acceleration, 3 jerk.

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``, world frame, length per time unit to the ``order``.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``. If ``order`` is not 0..3 (a ``TypeError`` if not an integer).
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        >>> import quatcurve as qc
        >>> c = qc.PositionCurve.bezier([[0, 0, 0], [1, 0, 0], [1, 1, 0]])
        >>> c([0.0, 0.5, 1.0])
        array([[0.  , 0.  , 0.  ],
               [0.75, 0.25, 0.  ],
               [1.  , 1.  , 0.  ]])
        >>> c(0.5, 2)   # a quadratic: constant acceleration 2 (p_0 − 2 p_1 + p_2)
        array([-2.,  2.,  0.])
        """
        o = as_order(order)
        out, shape = _run(self._native.eval, t, o, width=3 * (min(o, 3) + 1))
        return out[o].reshape(shape + (3,))


class RigidMotion(_Picklable):
    """A rigid motion ``(p(t), q(t))``: a position curve and an orientation curve on one domain.

    A pose ``(p, R)`` maps a body point ``x`` to the world point ``p + R x``. Positions and linear
    rates are world frame (length, length/time, ...); angular rates are physical (rad/s, ...) and
    body frame unless ``frame="world"``.

    ``RigidMotion(position_curve, orientation_curve)`` joins any :class:`quatcurve.PositionCurve`
    with any orientation curve of the package (a :class:`quatcurve.Curve`: ``Bezier``,
    ``Hermite``, ``BSpline`` and the results of its ``interpolate``, ``fit`` and
    ``minimum_energy``, ``PiecewiseSlerp``, ``HermiteSpline``, the baselines) whose domain is the
    same. The curves are shared, not copied (they are immutable); the motion pickles as the two
    curves. Or build both halves at once on one basis with :meth:`bspline`, :meth:`bezier`,
    :meth:`hermite`, :meth:`hermite_spline`, :meth:`interpolate` or :meth:`fit`. ``m(t)`` returns
    ``(positions, Rotation)``.

    Parameters
    ----------
    position_curve : PositionCurve
        The position half.
    orientation_curve : Curve
        The orientation half, on the same domain as ``position_curve`` (to 1e-12 relative).

    Raises
    ------
    ValueError
        If the domains differ (naming ``orientation_curve``).
    TypeError
        If ``position_curve`` is not a :class:`quatcurve.PositionCurve` or ``orientation_curve``
        not a :class:`quatcurve.Curve`.

    See Also
    --------
    quatcurve.sweep : The surface a 2-D profile sweeps along a motion.

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> p = qc.PositionCurve.interpolate([0, 1, 2], [[0, 0, 0], [1, 0, 0], [1, 1, 0]], order=3)
    >>> q = qc.BSpline.interpolate([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1]]))
    >>> m = qc.RigidMotion(p, q)
    >>> m.pose(1.0)[0].round(12), m.orientation_curve is q
    (array([1., 0., 0.]), True)
    >>> qc.RigidMotion(p, qc.BSpline(R.from_rotvec([[0, 0, 0], [0, 0, 1]])))
    Traceback (most recent call last):
    ...
    ValueError: orientation_curve: its domain (0.0, 1.0) differs from position_curve's (0.0, 2.0)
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
        """The :class:`quatcurve.PositionCurve` this motion was built from, or ``None``.

        Set by ``RigidMotion(p, q)`` and :meth:`fit`; ``None`` for the other constructors, whose
        halves live in the native object.

        Examples
        --------
        >>> import quatcurve as qc
        >>> p = qc.PositionCurve.bezier([[0, 0, 0], [1, 0, 0]])
        >>> qc.RigidMotion(p, qc.Bezier([[0, 0, 0, 1], [0, 0, 1, 1]])).position_curve is p
        True
        >>> m = qc.RigidMotion.bezier([[0, 0, 0], [1, 0, 0]], [[0, 0, 0, 1], [0, 0, 1, 1]])
        >>> m.position_curve is None
        True
        """
        parts = getattr(self, "_parts", None)
        return None if parts is None else parts[0]

    @property
    def orientation_curve(self) -> Any:
        """The orientation curve (a :class:`quatcurve.Curve`) this motion was built from, or ``None``.

        Set as :attr:`position_curve` is; after :meth:`fit`, the fitted :class:`quatcurve.BSpline`.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> t = np.linspace(0, 1, 20)
        >>> turn = R.from_rotvec(np.c_[0 * t, 0 * t, t])
        >>> m, rep = qc.RigidMotion.fit(t, np.c_[t, 0 * t, 0 * t], turn, num_control=4)
        >>> type(m.orientation_curve).__name__
        'BSpline'
        """
        parts = getattr(self, "_parts", None)
        return None if parts is None else parts[1]

    # -- constructors -------------------------------------------------------------------------
    @classmethod
    @_form_not_frame
    def bspline(cls, positions: ArrayLike, rotations: Any, order: int = 4, knots: Optional[ArrayLike] = None,
                t0: float = 0.0, dt: float = 1.0, form: str = "local", extrapolate: str = "raise",
                keep_signs: bool = False, scalar_first: bool = False) -> "RigidMotion":
        """Build the B-spline motion with control poses ``(positions[i], rotations[i])``.

        Both halves on the same knots: a :meth:`quatcurve.PositionCurve.bspline` and a
        :class:`quatcurve.BSpline`. ``knots=None``: uniform, pose ``i`` at ``t0 + i·dt``, phantom
        ends so the motion starts at pose 0 and ends at the last pose (both halves:
        ``p_{−1} = 2p_0 − p_1``, ``q_{−1} = q_0 q_1⁻¹ q_0``).

        Parameters
        ----------
        positions : array_like, shape (n, 3)
            Control positions (world frame, length).
        rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
            Control rotations, one per position: a ``Rotation`` or quaternions (scalar-last unless
            ``scalar_first``), finite and non-zero (normalised).
        order : int, optional
            The order (default 4, cubic).
        knots : array_like, shape (n + order,), optional
            Non-decreasing knots; ``None`` (default) for uniform ones.
        t0 : float, optional
            The time of pose 0 with uniform knots (default 0).
        dt : float, optional
            The uniform knot spacing (``> 0``), default 1.
        form : {'local', 'global'}, optional
            The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
            ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
            reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
            frame of returned rates (``frame=`` here raises ``TypeError``).
        extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
            What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
            the end pose with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
            curve repeated with its period (see :class:`quatcurve.Curve`).
        keep_signs : bool, optional
            Keep the quaternion signs as given. By default each rotation is sign-aligned with its
            predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.

        Returns
        -------
        RigidMotion
            The motion.

        Raises
        ------
        ValueError
            If a quaternion is not finite or is zero, a shape or count is wrong, times are not finite
            or not increasing, or an option is not one of its choices; the message names the argument
            and the first offending index.
        TypeError
            If an argument has the wrong type (a flag that is not a bool, a count that is not an
            integer), or ``frame=`` is given (the construction form is ``form=``).

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 1]],
        ...                            R.from_rotvec([[0, 0, 0], [0, 0, 0.5], [0, 0.5, 0.5], [0, 1, 1]]))
        >>> m.domain
        (0.0, 3.0)
        >>> p, r = m.pose(3.0)   # ends at the last control pose
        >>> p.round(12), r.as_rotvec().round(12) + 0.0
        (array([3., 1., 1.]), array([0., 1., 1.]))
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
        """Build the Bézier motion of degree ``n`` from ``n + 1`` control poses over ``times``.

        Both halves on the Bernstein basis: :meth:`quatcurve.PositionCurve.bezier` and
        :class:`quatcurve.Bezier`.

        Parameters
        ----------
        positions : array_like, shape (n + 1, 3)
            Control positions (world frame, length).
        rotations : scipy.spatial.transform.Rotation or array_like, shape (n + 1, 4)
            Control rotations, one per position: a ``Rotation`` or quaternions (scalar-last unless
            ``scalar_first``), finite and non-zero (normalised).
        times : (float, float), optional
            The interval ``(t0, t1)``, ``t0 < t1``; default ``(0, 1)``.
        form : {'local', 'global'}, optional
            The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
            ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
            reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
            frame of returned rates (``frame=`` here raises ``TypeError``).
        extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
            What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
            the end pose with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
            curve repeated with its period (see :class:`quatcurve.Curve`).
        keep_signs : bool, optional
            Keep the quaternion signs as given. By default each rotation is sign-aligned with its
            predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.

        Returns
        -------
        RigidMotion
            The motion, from the first control pose to the last.

        Raises
        ------
        ValueError
            If a quaternion is not finite or is zero, a shape or count is wrong, times are not finite
            or not increasing, or an option is not one of its choices; the message names the argument
            and the first offending index.
        TypeError
            If an argument has the wrong type (a flag that is not a bool, a count that is not an
            integer), or ``frame=`` is given (the construction form is ``form=``).

        Examples
        --------
        >>> import quatcurve as qc
        >>> m = qc.RigidMotion.bezier([[0, 0, 0], [1, 0, 0]], [[0, 0, 0, 1], [0, 0, 1, 1]], times=(0, 2))
        >>> m.velocity(1.0), m.angular_velocity(1.0).round(8)   # 1 length in 2 s; a quarter turn in 2 s
        (array([0.5, 0. , 0. ]), array([0.        , 0.        , 0.78539816]))
        """
        return _make(cls, "motion_bezier", as_points(positions, "positions"), as_quats(rotations, "rotations", scalar_first),
                     *as_interval(times), **_options(form, extrapolate, keep_signs))

    @classmethod
    @_form_not_frame
    def hermite(cls, positions: ArrayLike, rotations: Any, velocities: ArrayLike, angular_velocities: ArrayLike,
                times: Tuple[float, float] = (0.0, 1.0), revolutions: int = 0, form: str = "local",
                extrapolate: str = "raise", keep_signs: bool = False, scalar_first: bool = False) -> "RigidMotion":
        """Build the cubic Hermite motion between two end states (paper §5.2 for the orientation).

        Parameters
        ----------
        positions : array_like, shape (2, 3)
            Start and end positions (world frame, length).
        rotations : scipy.spatial.transform.Rotation or array_like, shape (2, 4)
            Start and end orientations.
        velocities : array_like, shape (2, 3)
            Start and end linear velocities (world frame, length per time unit).
        angular_velocities : array_like, shape (2, 3)
            Start and end body angular velocities (rad per time unit).
        times : (float, float), optional
            The interval ``(t0, t1)``, ``t0 < t1``; default ``(0, 1)``.
        revolutions : int, optional
            Extra whole turns of the orientation (as :class:`quatcurve.Hermite`'s), default 0.
        form : {'local', 'global'}, optional
            The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
            ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
            reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
            frame of returned rates (``frame=`` here raises ``TypeError``).
        extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
            What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
            the end pose with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
            curve repeated with its period (see :class:`quatcurve.Curve`).
        keep_signs : bool, optional
            Keep the quaternion signs as given. By default each rotation is sign-aligned with its
            predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.

        Returns
        -------
        RigidMotion
            The motion, meeting the four end conditions.

        Raises
        ------
        ValueError
            If a quaternion is not finite or is zero, a shape or count is wrong, times are not
            finite or not increasing, or an option is not one of its choices; the message names the
            argument and the first offending index. If an array does not hold 2 rows (naming it), or
            ``revolutions`` is beyond ``±(2³¹ − 1)``.
        TypeError
            If an argument has the wrong type (a flag that is not a bool, a count that is not an
            integer), or ``frame=`` is given (the construction form is ``form=``).

        See Also
        --------
        quatcurve.Hermite : The orientation half alone.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> m = qc.RigidMotion.hermite([[0, 0, 0], [2, 0, 0]], R.from_rotvec([[0, 0, 0], [0, 0, 1]]),
        ...                            [[1, 0, 0], [1, 0, 0]], [[0, 0, 1], [0, 0, 1]], times=(0, 2))
        >>> m.velocity([0.0, 2.0]), m.angular_velocity([0.0, 2.0])
        (array([[1., 0., 0.],
               [1., 0., 0.]]), array([[0., 0., 1.],
               [0., 0., 1.]]))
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
        """Build the piecewise cubic Hermite motion through keyframe poses (C¹).

        Both halves on one piecewise Hermite basis: :meth:`quatcurve.PositionCurve.cubic_hermite`
        and :class:`quatcurve.HermiteSpline`.

        Parameters
        ----------
        times : array_like, shape (n,)
            Keyframe times, finite and strictly increasing, at least 2.
        positions : array_like, shape (n, 3)
            Keyframe positions (world frame, length).
        rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
            Keyframe rotations, one per time: a ``Rotation`` or quaternions (scalar-last unless
            ``scalar_first``), finite and non-zero (normalised).
        velocities : array_like, shape (n, 3), optional
            Linear velocities at the keyframes (world frame, length per time unit); ``None``
            (default): three-point estimates.
        angular_velocities : array_like, shape (n, 3), optional
            Body angular velocities at the keyframes (rad per time unit); ``None`` (default):
            the estimate of :class:`quatcurve.HermiteSpline`.
        form : {'local', 'global'}, optional
            The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
            ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
            reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
            frame of returned rates (``frame=`` here raises ``TypeError``).
        extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
            What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
            the end pose with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
            curve repeated with its period (see :class:`quatcurve.Curve`).
        keep_signs : bool, optional
            Keep the quaternion signs as given. By default each rotation is sign-aligned with its
            predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.

        Returns
        -------
        RigidMotion
            The motion through the keyframe poses.

        Raises
        ------
        ValueError
            If a quaternion is not finite or is zero, a shape or count is wrong, times are not finite
            or not increasing, or an option is not one of its choices; the message names the argument
            and the first offending index.
        TypeError
            If an argument has the wrong type (a flag that is not a bool, a count that is not an
            integer), or ``frame=`` is given (the construction form is ``form=``).

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> m = qc.RigidMotion.hermite_spline([0, 1, 2], [[0, 0, 0], [1, 0, 0], [2, 1, 0]],
        ...                                   R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 3]]))
        >>> m.velocity(1.0), m.angular_velocity(1.0).round(12)   # the mean of the chords either side
        (array([1. , 0.5, 0. ]), array([0. , 0. , 1.5]))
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
        """Build the B-spline motion of ``order`` (3..6) through keyframe poses at ``times``.

        The interpolating B-spline in R³ and :meth:`quatcurve.BSpline.interpolate` in SO(3) on the
        same knots (paper Fig. 10): ``order``-fold ends, interior knots at the keyframe times for
        even orders, at their midpoints for odd ones; C^(order−2).

        Parameters
        ----------
        times : array_like, shape (n,)
            Keyframe times, finite and strictly increasing, at least 2.
        positions : array_like, shape (n, 3)
            Keyframe positions (world frame, length).
        rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
            Keyframe rotations, one per time: a ``Rotation`` or quaternions (scalar-last unless
            ``scalar_first``), finite and non-zero (normalised).
        order : int, optional
            The order, 3..6 (default 4, cubic).
        start, end : str or array_like or tuple, optional
            End conditions for both halves, those of :meth:`quatcurve.BSpline.interpolate`:

            - ``'natural'`` (default): zero linear and angular acceleration (orders 5–6: and
              jerk);
            - ``'periodic'`` (both ends; even orders; the last keyframe pose the same as the
              first): a closed motion, positions, velocities, accelerations, Ω and Ω̇ equal at
              the seam;
            - ω (a 3-vector) or ``('clamped', ω)``: the body angular velocity (rad/s) at that end,
              the position half natural;
            - ``('clamped', ω, v)``: body angular velocity ω and linear velocity v (world frame,
              length/time); either may be ``None`` for a natural end of that half.
        velocities, angular_velocities : array_like, shape (2, 3), optional
            The (start, end) linear / body angular velocities (the same as clamping both ends;
            not together with a rate given in ``start``/``end`` for the same half, nor with
            periodic ends).
        form : {'local', 'global'}, optional
            The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
            ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
            reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
            frame of returned rates (``frame=`` here raises ``TypeError``).
        extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
            What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``,
            ``'clamp'`` the end pose with zero rates, ``'extend'`` the end spans continued,
            ``'wrap'`` the curve repeated with its period (see :class:`quatcurve.Curve`). ``'wrap'``
            suits periodic motions.
        keep_signs : bool, optional
            Keep the quaternion signs as given. By default each rotation is sign-aligned with its
            predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
        max_iterations : int, optional
            The orientation solver's most Newton iterations (``>= 1``), default 50 (the position
            half is a linear solve).
        tolerance : float, optional
            The orientation keyframe error to reach (rad, ``> 0``), default 1e-12.
        return_info : bool, optional
            Also return ``(iterations, max_keyframe_error)`` of the orientation solve.

        Returns
        -------
        motion : RigidMotion
            The interpolating motion.
        info : tuple of (int, float)
            Only with ``return_info=True``.

        Raises
        ------
        ValueError
            If the keyframes are bad (naming the argument and index), an end condition is not one
            of the forms above, a rate is given twice or with periodic ends, ``velocities`` /
            ``angular_velocities`` is not ``(2, 3)``, or the orientation solve does not reach
            ``tolerance`` (a plain ``ValueError`` naming ``times, rotations``; very uneven time
            steps or large turns between keyframes make it hard).
        TypeError
            If a flag is not a bool, a count not an integer, or ``frame=`` is given.

        See Also
        --------
        quatcurve.BSpline.interpolate : The orientation half alone.
        quatcurve.PositionCurve.interpolate : The position half alone.

        Examples
        --------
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
        except _native.ConvergenceError as e:
            raise _native.ConvergenceError(f"times, rotations: no interpolating motion found ({e}; max_iterations = {args[12]}, "
                             f"tolerance = {args[13]!r}); very uneven time steps or large turns between keyframes "
                             "make it hard") from None
        m = _wrap(cls, native, "motion_interpolate", *args, **opts)
        return (m, (iterations, error)) if info else m

    @classmethod
    def fit(cls, times: ArrayLike, positions: ArrayLike, rotations: Any, num_control: Optional[int] = None,
            dt: Optional[float] = None, order: int = 4, smoothing: Any = 0.0, weights: Optional[ArrayLike] = None, *,
            knots: Optional[ArrayLike] = None, position_smoothing: Optional[float] = None,
            scalar_first: bool = False, **orientation_options: Any) -> Tuple["RigidMotion", "MotionFitReport"]:
        """Fit a least-squares motion to noisy pose samples, both halves on shared knots.

        :meth:`quatcurve.BSpline.fit` for the orientations and, on the same knots, the linear
        least-squares B-spline for the positions, which minimises
        ``Σ w_s |p(t_s) − y_s|² + λ ∫|p''|² dt`` (the integral over the whole domain, exact) —
        the orientation fit's terms with the rotation residual replaced by the position residual,
        so ``smoothing`` λ has the same units (s³ with dimensionless weights).

        Parameters
        ----------
        times : array_like, shape (m,)
            Sample times, finite and strictly increasing.
        positions : array_like, shape (m, 3)
            Position samples (world frame, length), one per time.
        rotations : scipy.spatial.transform.Rotation or array_like, shape (m, 4)
            Orientation samples, one per time: a ``Rotation`` or quaternions (scalar-last unless
            ``scalar_first``), finite and non-zero (normalised).
        num_control : int, optional
            The number of control poses on clamped uniform knots over the sample times (as
            :meth:`quatcurve.BSpline.fit`). Give exactly one of ``num_control``, ``dt`` and
            ``knots``.
        dt : float, optional
            The same with knot spacing at most ``dt`` (``> 0``): ``ceil((t_last − t_first)/dt)``
            spans, at most 4 per sample.
        order : int, optional
            The B-spline order (default 4, cubic).
        smoothing : float or 'auto', optional
            The λ of the orientations (and, by default, the positions); ``'auto'``: chosen by
            generalised cross-validation on the orientations (see :meth:`quatcurve.BSpline.fit`).
            Default 0.
        weights : array_like, shape (m,), optional
            One weight per sample (finite, ``>= 0``, not all zero), for both halves.
        knots : array_like, optional
            Explicit knots (``num_control + order`` values).
        position_smoothing : float, optional
            The λ of the positions (``>= 0``) when it should differ from the orientations' (position
            and rotation noise are in different units); by default the orientations'
            ``smoothing`` — or, with ``smoothing='auto'``, the λ the orientation fit chose
            (``report.smoothing``).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
        **orientation_options
            Every other keyword goes to :meth:`quatcurve.BSpline.fit` unchanged
            (``angular_velocities``, ``gyro_weight``, ``gyro_times``, ``estimate_gyro_bias``,
            ``loss``, ``loss_scale``, ``energy``, ``inertia``, ``max_iterations``, ``tolerance``,
            ``allow_unconverged``, ``form``, ``extrapolate``, ...).

        Returns
        -------
        motion : RigidMotion
            The fitted motion; its :attr:`orientation_curve` is the fitted
            :class:`quatcurve.BSpline`, its :attr:`position_curve` the fitted positions.
        report : MotionFitReport
            The orientation fit's :class:`quatcurve.FitReport` (its fields read through:
            ``report.converged``, ``report.rms_orientation``, ...) plus ``rms_position``
            (length, weighted RMS) and ``position_smoothing`` (the λ used).

        Raises
        ------
        ValueError
            If not exactly one of ``num_control``, ``dt`` and ``knots`` is given, ``positions``
            has not one row per time, ``dt`` gives more than 4 knot spans per sample, a weight is
            bad, or :meth:`quatcurve.BSpline.fit` refuses its arguments (its errors are raised as
            they are).
        ConvergenceError
            If the orientation fit stops before its tolerance (unless ``allow_unconverged``).
        TypeError
            For an unknown keyword (from :meth:`quatcurve.BSpline.fit`) or a wrong type.

        See Also
        --------
        quatcurve.BSpline.fit : The orientation half, with every option explained.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> t = np.linspace(0, 2, 200)
        >>> r = R.from_rotvec(np.c_[np.sin(t), t, 0 * t])
        >>> m, rep = qc.RigidMotion.fit(t, np.c_[t, t ** 2, 0 * t], r, num_control=8)
        >>> rep.converged, bool(rep.rms_position < 1e-12), bool(rep.rms_orientation < 1e-3)
        (True, True, True)

        Noisy poses of a helix (0.02 length, 0.01 rad per axis), knots every 0.5 s, λ chosen
        for the orientations and given for the positions: the fitted positions are nearer the
        truth than the samples:

        >>> rng = np.random.default_rng(0)
        >>> t = np.linspace(0, 4, 200)
        >>> truth = np.c_[np.cos(t), np.sin(t), 0.2 * t]
        >>> y = truth + rng.normal(scale=0.02, size=truth.shape)
        >>> noise = R.from_rotvec(rng.normal(scale=0.01, size=(200, 3)))
        >>> r = R.from_rotvec(np.c_[0 * t, 0 * t, t]) * noise
        >>> m, rep = qc.RigidMotion.fit(t, y, r, dt=0.5, smoothing="auto", position_smoothing=1e-3)
        >>> err = np.sqrt(np.mean(np.sum((m.position(t) - truth) ** 2, axis=1)))
        >>> bool(err < 0.5 * rep.rms_position), rep.position_smoothing
        (True, 0.001)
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
        """``(t_start, t_end)``, the times the motion is defined on.

        Examples
        --------
        >>> import quatcurve as qc
        >>> qc.RigidMotion.bezier([[0, 0, 0], [1, 0, 0]], [[0, 0, 0, 1], [0, 0, 1, 1]], times=(1, 3)).domain
        (1.0, 3.0)
        """
        return self._native.domain()

    def __repr__(self) -> str:
        return f"RigidMotion(domain={self.domain})"

    def kinematics(self, t: ArrayLike, order: int = 2, frame: str = "body",
                   scalar_first: bool = False) -> MotionKinematics:
        """Evaluate the pose and the rates up to ``order`` (0..3) in one pass.

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).
        order : int, optional
            The highest derivative returned, 0..3 (default 2); the fields beyond it are ``None``.
        frame : {'body', 'world'}, optional
            Frame of the angular rates: ``'body'`` (default) or ``'world'`` (``R(q) Ω``).
        scalar_first : bool, optional
            Return the quaternions ``(w, x, y, z)`` instead of scalar-last ``(x, y, z, w)``.

        Returns
        -------
        MotionKinematics
            A :class:`quatcurve.MotionKinematics` with the fields of :class:`quatcurve.Kinematics`
            (``q``, ``omega``, ``alpha``, ``jerk``) plus ``position``, ``velocity``,
            ``acceleration``, ``linear_jerk`` (world frame), each ``t.shape + (3,)`` or ``None``.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``. If ``order`` is not 0..3 or ``frame`` not ``'body'`` or ``'world'``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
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
        """Evaluate the poses: positions and orientations at ``t`` (also ``m(t)``).

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).

        Returns
        -------
        positions : ndarray
            Shape ``t.shape + (3,)``, world frame.
        rotations : scipy.spatial.transform.Rotation
            The orientations (a single one for a scalar ``t``).

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]])   # 1 rad/s about z
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], keys)   # 1 length/s along x
        >>> p, r = m(1.0)
        >>> p, r.as_rotvec()
        (array([1., 0., 0.]), array([0., 0., 1.]))
        """
        k = self.kinematics(t, 0)
        return k.position, Rotation.from_quat(k.q)

    __call__ = pose

    def position(self, t: ArrayLike) -> np.ndarray:
        """Evaluate the positions p(t) (world frame).

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``, length.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]])   # 1 rad/s about z
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], keys)   # 1 length/s along x
        >>> m.position([0.0, 0.5, 2.0]).round(12)
        array([[0. , 0. , 0. ],
               [0.5, 0. , 0. ],
               [2. , 0. , 0. ]])
        """
        return self.kinematics(t, 0).position

    def as_quat(self, t: ArrayLike, scalar_first: bool = False) -> np.ndarray:
        """Evaluate the orientation quaternions (continuous in t, not sign-canonicalised).

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).
        scalar_first : bool, optional
            Return ``(w, x, y, z)`` instead of the default scalar-last ``(x, y, z, w)``.

        Returns
        -------
        ndarray
            Shape ``t.shape + (4,)``.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]])   # 1 rad/s about z
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], keys)   # 1 length/s along x
        >>> m.as_quat(1.0, scalar_first=True).round(8)   # 1 rad about z
        array([0.87758256, 0.        , 0.        , 0.47942554])
        """
        return self.kinematics(t, 0, scalar_first=scalar_first).q

    def velocity(self, t: ArrayLike) -> np.ndarray:
        """Evaluate the linear velocity p′(t) (world frame, length per time unit).

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]])   # 1 rad/s about z
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], keys)   # 1 length/s along x
        >>> m.velocity(0.5)
        array([1., 0., 0.])
        """
        return self.kinematics(t, 1).velocity

    def acceleration(self, t: ArrayLike) -> np.ndarray:
        """Evaluate the linear acceleration p″(t) (world frame, length per time unit squared).

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        A quadratic Bézier path accelerates at ``2 (p_0 − 2 p_1 + p_2)/h²``:

        >>> import quatcurve as qc
        >>> m = qc.RigidMotion.bezier([[0, 0, 0], [0, 0, 0], [1, 0, 0]], [[0, 0, 0, 1]] * 3)
        >>> m.acceleration([0.0, 1.0])
        array([[2., 0., 0.],
               [2., 0., 0.]])
        """
        return self.kinematics(t, 2).acceleration

    def angular_velocity(self, t: ArrayLike, frame: str = "body") -> np.ndarray:
        """Evaluate the angular velocity Ω (rad/s), body frame unless ``frame="world"``.

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).
        frame : {'body', 'world'}, optional
            Frame of the angular rates: ``'body'`` (default) or ``'world'`` (``R(q) Ω``).

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``, rad per time unit.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``. If ``frame`` is not ``'body'`` or ``'world'``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]])   # 1 rad/s about z
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], keys)   # 1 length/s along x
        >>> m.angular_velocity(0.5).round(12)
        array([0., 0., 1.])
        """
        return self.kinematics(t, 1, frame).omega

    def angular_acceleration(self, t: ArrayLike, frame: str = "body") -> np.ndarray:
        """Evaluate the angular acceleration Ω̇ (rad/s²), body frame unless ``frame="world"``.

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).
        frame : {'body', 'world'}, optional
            Frame of the angular rates: ``'body'`` (default) or ``'world'`` (``R(q) Ω``).

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``, rad per time unit squared.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``. If ``frame`` is not ``'body'`` or ``'world'``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        About one axis the angle of a quadratic Bézier is ``t²`` here, so Ω̇ = 2 rad/s²:

        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> m = qc.RigidMotion.bezier([[0, 0, 0]] * 3, R.from_rotvec([[0, 0, 0], [0, 0, 0], [0, 0, 1]]))
        >>> m.angular_acceleration(0.5).round(12)
        array([0., 0., 2.])
        """
        return self.kinematics(t, 2, frame).alpha

    def transform_points(self, t: ArrayLike, points: ArrayLike) -> np.ndarray:
        """Map body points to the world at times ``t``: ``p(t) + R(t) x``.

        Parameters
        ----------
        t : float or array_like
            Times, in the motion's time unit: a scalar or an array of any shape, inside the domain
            (or as the motion's ``extrapolate`` allows).
        points : array_like, shape (n, 3)
            Points ``x`` fixed in the body (finite).

        Returns
        -------
        ndarray
            World points: shape ``(n, 3)`` for a scalar ``t``, ``t.shape + (n, 3)`` otherwise.

        Raises
        ------
        ValueError
            If a time is not finite, or outside the domain of a motion built with ``extrapolate='raise'``;
            the message names the first one, ``t[i]`` (``t[i, j]`` for an N-d ``t``). Also for an empty
            ``t``. If ``points`` is not ``(n, 3)`` or not finite (naming the row).
        TypeError
            If ``t`` is not numeric.
        MemoryError
            If the result would need more than the free memory.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]])   # 1 rad/s about z
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], keys)   # 1 length/s along x
        >>> m.transform_points(1.0, [[1, 0, 0], [0, 1, 0]]).round(6)   # at p = (1, 0, 0), 1 rad about z
        array([[1.540302, 0.841471, 0.      ],
               [0.158529, 0.540302, 0.      ]])
        >>> m.transform_points([0.5, 1.5, 2.0], [[0, 0, 0], [1, 0, 0]]).shape
        (3, 2, 3)
        """
        pts = as_points(points, "points")
        flat, shape = _eval_times(t)
        check_alloc(24 * flat.size * len(pts), "{} points at each of {} times", len(pts), flat.size)
        out = np.stack([self._native.transform_points(float(ti), pts) for ti in flat]) if flat.size else \
            np.zeros((0,) + pts.shape)
        return out.reshape(shape + pts.shape)

    def transform_frame(self, t: float, position: ArrayLike, rotation: Any) -> Tuple[np.ndarray, Rotation]:
        """Compute the world pose at time ``t`` of a frame fixed in the body.

        A frame at ``(position, rotation)`` in body coordinates (a sensor, a tool) is at
        ``(p(t) + R(t) position, R(t) rotation)`` in the world.

        Parameters
        ----------
        t : float
            One time, inside the domain.
        position : array_like, shape (3,)
            The frame's origin in body coordinates.
        rotation : scipy.spatial.transform.Rotation or array_like, shape (4,)
            The frame's orientation in the body: a single ``Rotation`` or a scalar-last
            quaternion.

        Returns
        -------
        position : ndarray, shape (3,)
            The frame's origin in the world.
        rotation : scipy.spatial.transform.Rotation
            The frame's orientation in the world, ``R(t) · rotation``.

        Raises
        ------
        ValueError
            If ``t`` is not finite or outside the domain, ``position`` is not a finite 3-vector,
            or ``rotation`` is not a single rotation.
        TypeError
            If ``t`` is not a real number (an array, say).

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]])   # 1 rad/s about z
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], keys)   # 1 length/s along x
        >>> p, r = m.transform_frame(2.0, [0, 1, 0], R.from_rotvec([0, 0, 1]))
        >>> p.round(6), r.as_rotvec().round(12)   # the frame turned by 2 + 1 rad about z
        (array([ 1.090703, -0.416147,  0.      ]), array([0., 0., 3.]))
        """
        t = as_real(t, "t")
        p = self.transform_points(t, as_vec3(position, "position")[None, :])[0]
        if isinstance(rotation, Rotation) and not rotation.single:
            raise ValueError(f"rotation must be a single rotation, got {len(rotation)}")
        r = rotation if isinstance(rotation, Rotation) else Rotation.from_quat(as_quats([rotation], "rotation")[0])
        return p, self.pose(t)[1] * r

    def sample(self, samples: Union[int, ArrayLike] = 100) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sample the motion: times, positions and quaternions over the domain.

        Parameters
        ----------
        samples : int or array_like, optional
            A count (``>= 2``, default 100) of equally spaced times over the domain, both ends
            included, or the times themselves (finite, strictly increasing).

        Returns
        -------
        times : ndarray, shape (m,)
            The sample times.
        positions : ndarray, shape (m, 3)
            The positions there (world frame).
        quats : ndarray, shape (m, 4)
            The orientations there, scalar-last.

        Raises
        ------
        ValueError
            If ``samples`` is a count below 2 (or not an integer), or times that are not finite,
            strictly increasing or inside the domain (the message names ``samples[i]``).
        MemoryError
            If the samples would need more than the free memory.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]])   # 1 rad/s about z
        >>> m = qc.RigidMotion.bspline([[0, 0, 0], [1, 0, 0], [2, 0, 0]], keys)   # 1 length/s along x
        >>> t, p, q = m.sample(3)
        >>> t, p[:, 0].round(12), q.shape
        (array([0., 1., 2.]), array([0., 1., 2.]), (3, 4))
        """
        t = _sample_times(self.domain, samples)
        try:
            k = self.kinematics(t, 0)
        except ValueError as e:  # the core names the times t[i]
            raise rename_t_error(e, "samples") from None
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
    """Sweep a 2-D profile along a rigid motion into a triangle mesh.

    Profile point ``(a, b)`` is the body point ``a·u + b·v`` (``plane=(u, v)``, default body x and
    y). Vertex ``i·m + j`` is profile point ``j`` at sample ``i``; the quad between samples i, i+1
    and points j, j+1 gives triangles ``[(i,j), (i,j+1), (i+1,j+1)]`` and
    ``[(i,j), (i+1,j+1), (i+1,j)]``, so a counter-clockwise profile moving along ``+R(u × v)`` has
    outward normals.

    Parameters
    ----------
    motion : RigidMotion
        The :class:`quatcurve.RigidMotion` to sweep along.
    profile : array_like, shape (m, 2)
        The profile points (finite), in the ``plane``; do not repeat the first point to close it.
    samples : int or array_like, optional
        A count (``>= 2``, default 64) of equally spaced times over the domain, or the times
        themselves (finite, strictly increasing).
    closed : bool, optional
        Wrap the profile into a tube (default): every edge is shared by two faces in opposite
        directions except the two end loops, Euler characteristic 0. ``False``: a ribbon.
    caps : bool, optional
        Triangulate the end loops (ear clipping) into a closed, consistently oriented surface
        with Euler characteristic 2.
    plane : (array_like, array_like), optional
        The body vectors ``(u, v)`` (finite, non-zero, not parallel) the profile's two
        coordinates run along; default the body x and y axes.

    Returns
    -------
    vertices : ndarray, shape (s·m, 3)
        World positions, ``s`` samples of ``m`` profile points.
    faces : ndarray of int64, shape (F, 3)
        Triangles as vertex indices: ``F = 2 (s − 1) m`` for a tube, ``2 (s − 1)(m − 1)`` for a
        ribbon, plus ``2 (m − 2)`` with caps.

    Raises
    ------
    ValueError
        If ``profile`` is not ``(m, 2)`` or not finite, a profile point repeats its predecessor
        (cyclically when ``closed``), a closed profile lies on one line, ``plane`` is degenerate,
        ``samples`` is bad (a time outside the domain: ``samples[i]``), or a swept vertex is not finite (profile or positions too large).
    TypeError
        If ``motion`` is not a :class:`quatcurve.RigidMotion` or a flag is not a bool.
    MemoryError
        If the mesh would need more than the free memory.

    Examples
    --------
    A square tube along a straight motion that turns a quarter turn about its path:

    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> m = qc.RigidMotion.bezier([[0, 0, 0], [0, 0, 2]], R.from_rotvec([[0, 0, 0], [0, 0, np.pi / 2]]))
    >>> square = [[1, 0], [0, 1], [-1, 0], [0, -1]]
    >>> v, f = qc.sweep(m, square, samples=5)
    >>> v.shape, f.shape, f.dtype
    ((20, 3), (32, 3), dtype('int64'))
    >>> v[-4:].round(12) + 0.0   # the last loop: turned by π/2, at z = 2
    array([[ 0.,  1.,  2.],
           [-1.,  0.,  2.],
           [ 0., -1.,  2.],
           [ 1.,  0.,  2.]])

    With caps the surface is closed, Euler characteristic V − E + F = 2:

    >>> v, f = qc.sweep(m, square, samples=5, caps=True)
    >>> edges = {tuple(sorted(e)) for tri in f.tolist() for e in zip(tri, tri[1:] + tri[:1])}
    >>> len(v) - len(edges) + len(f)
    2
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
    try:
        verts, faces = _native.sweep(motion._native, prof, t, closed, caps, u, v)
    except ValueError as e:  # the core names the sample times times[i]
        raise rename_t_error(e, "samples", core="times") from None
    bad = ~np.isfinite(verts).all(axis=1)
    if bad.any():
        i, j = divmod(int(np.argmax(bad)), len(prof))
        raise ValueError(f"the swept vertex of profile[{j}] at samples[{i}] (t = {float(t[i])!r}) is not finite: "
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
