"""The base class of every Python curve: evaluation, rates, Jacobians and pickling over a native curve.

One subclass per curve kind lives in its own module (``_bezier``, ``_bspline``,
``_hermite_spline``, ``baselines``). Adding a curve kind: write a native constructor
(crates/quatcurve-py/src/lib.rs), then a subclass of :class:`Curve` whose ``__init__`` converts
its arguments with ``quatcurve._convert``, builds the native curve and calls
``Curve.__init__(self, native, args, kwargs)`` with the canonical constructor arguments (they are
what pickling replays).
"""

from __future__ import annotations

import functools
from typing import Any, Callable, Dict, NamedTuple, Optional, Tuple, TypeVar, Union

import numpy as np
from scipy.spatial.transform import Rotation

from . import _native
from ._convert import (as_choice, as_eval_times, as_flag, as_int, as_order, as_real, as_rotation, as_single_rotation, as_world,
                       check_alloc, frozen, reindex_t_error)

__all__ = ["Curve", "Kinematics"]

ArrayLike = Any
Times = Union[float, ArrayLike]
F = TypeVar("F", bound=Callable[..., Any])



class Kinematics(NamedTuple):
    """Orientation and physical angular rates at many times (``None`` beyond the order asked).

    Returned by :meth:`quatcurve.Curve.kinematics`. A rigid motion's
    :class:`quatcurve.MotionKinematics` starts with the same four fields.

    Parameters
    ----------
    q : ndarray
        Unit quaternions, shape ``t.shape + (4,)``, scalar-last unless ``scalar_first=True`` was
        asked for; the sign is the curve's own (continuous in t).
    omega : ndarray or None
        Angular velocity Ω (rad/s), shape ``t.shape + (3,)``, in the frame asked for;
        ``None`` for ``order < 1``.
    alpha : ndarray or None
        Angular acceleration Ω̇ (rad/s²), shape ``t.shape + (3,)``; ``None`` for ``order < 2``.
    jerk : ndarray or None
        Angular jerk Ω̈ (rad/s³), shape ``t.shape + (3,)``; ``None`` for ``order < 3``.

    See Also
    --------
    quatcurve.Curve.kinematics : What returns it.

    Examples
    --------
    A slerp from the identity to a quarter turn about z in 1 s turns at π/2 rad/s:

    >>> import quatcurve as qc
    >>> k = qc.PiecewiseSlerp([0, 1], [[0, 0, 0, 1], [0, 0, 1, 1]]).kinematics([0.5], 1)
    >>> k.omega.round(12), k.alpha is None
    (array([[0.        , 0.        , 1.57079633]]), True)
    """

    q: np.ndarray
    omega: Optional[np.ndarray] = None
    alpha: Optional[np.ndarray] = None
    jerk: Optional[np.ndarray] = None


def _rebuild(cls: type, args: tuple, kwargs: dict) -> "Curve":
    return cls(*args, **kwargs)


class Curve:
    """A unit-quaternion curve q(t) on ``domain`` with exact physical angular rates.

    The base class of every orientation curve of the package; not built directly: use
    :class:`quatcurve.Bezier`, :class:`quatcurve.Hermite`, :class:`quatcurve.BSpline`,
    :class:`quatcurve.PiecewiseSlerp`, :class:`quatcurve.HermiteSpline` or a baseline of
    :mod:`quatcurve.baselines`. Every curve evaluates orientations (``c(t)``, :meth:`as_quat`),
    physical angular rates (:meth:`angular_velocity`, :meth:`angular_acceleration`,
    :meth:`angular_jerk`, all at once with :meth:`kinematics`), quaternion derivatives
    (:meth:`quat_derivative`) and, for the cumulative curves, Jacobians with respect to the
    control rotations (:meth:`jacobian`). Curves are immutable and pickle.

    Angular rates are physical (rad/s, rad/s², rad/s³, per the curve's time unit),
    ``Ω = 2 q⁻¹ q'``, in the body frame unless ``frame="world"`` (``Ω_world = R(q) Ω``).

    Every constructor takes ``extrapolate``, what a time outside ``domain`` gives: ``"raise"``
    (default) raises ``ValueError`` naming ``t[i]``; ``"clamp"`` holds the end orientation with zero
    rates; ``"extend"`` continues the end spans (their polynomials, as scipy's ``RotationSpline``
    does); ``"wrap"`` repeats the curve with period ``t_end − t_start`` (for periodic curves).

    Parameters
    ----------
    native : NativeCurve
        The curve built by the Rust core (for subclass authors: a subclass's ``__init__``
        converts its arguments with ``quatcurve._convert`` and builds it).
    args : tuple
        The canonical positional constructor arguments of the subclass (copied; pickling
        replays ``type(self)(*args, **kwargs)``).
    kwargs : dict
        The canonical keyword constructor arguments (copied).

    See Also
    --------
    quatcurve.RigidMotion : An orientation curve joined with a position curve.

    Examples
    --------
    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.BSpline(R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2], [0, 0, 3]]))
    >>> c.domain
    (0.0, 3.0)
    >>> c(1.5).as_rotvec().round(6)
    array([0. , 0. , 1.5])
    >>> c(np.linspace(0, 3, 4), 1).round(12)   # body angular velocity, rad/s
    array([[0., 0., 1.],
           [0., 0., 1.],
           [0., 0., 1.],
           [0., 0., 1.]])

    A time outside the domain raises unless the curve extrapolates:

    >>> c(3.5)
    Traceback (most recent call last):
    ...
    ValueError: t[0] = 3.5 is outside the domain [0, 3]
    >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2], [0, 0, 3]])
    >>> qc.BSpline(keys, extrapolate="clamp").angular_velocity(3.5)
    array([0., 0., 0.])
    """

    _native: "_native.NativeCurve"

    def __init__(self, native: "_native.NativeCurve", args: tuple, kwargs: Dict[str, Any]) -> None:
        self._native = native
        self._args = frozen(args)  # copies: pickling must replay what was built, not the user's arrays now
        self._kwargs = frozen(kwargs)

    def __reduce__(self) -> Tuple[Callable[..., "Curve"], tuple]:
        return (_rebuild, (type(self), self._args, self._kwargs))

    def __repr__(self) -> str:
        a, b = self.domain
        return f"<quatcurve.{type(self).__name__} on [{a:g}, {b:g}]>"

    # -- evaluation ---------------------------------------------------------------------------

    @property
    def domain(self) -> Tuple[float, float]:
        """``(t_start, t_end)``, the times the curve is defined on, in the curve's time unit.

        Examples
        --------
        >>> import quatcurve as qc
        >>> qc.Bezier([[0, 0, 0, 1], [0, 0, 1, 1]], times=(2, 4)).domain
        (2.0, 4.0)
        """
        a, b = self._native.domain()
        return (float(a), float(b))

    def _run(self, method: Callable[..., np.ndarray], t: Times, *args: Any, width: int = 4) -> Tuple[Any, bool]:
        """``method(ts, *args)`` and whether ``t`` was a scalar; ``width`` floats per time are
        about to be allocated (checked against the free memory first)."""
        if t.__class__ is float:  # one time (the commonest call): nothing to check, copy or reindex
            return method(np.asarray(t), *args), True
        given = isinstance(t, np.ndarray)
        if given:  # before as_eval_times may copy t
            check_alloc(8 * (width + 1) * t.size, "t: {} values at each of {} times", width, t.size)
        ts, scalar = as_eval_times(t)
        if not given:
            check_alloc(8 * width * ts.size, "t: {} values at each of {} times", width, ts.size)
        try:
            return method(ts, *args), scalar
        except ValueError as e:
            raise reindex_t_error(e, ts.shape) from None

    def _rate(self, t: Times, order: int, frame: str) -> np.ndarray:
        if t.__class__ is float:  # one time: straight to the core
            return self._native.derivative_at(t, order, as_world(frame))
        return self._run(self._native.derivative, t, order, as_world(frame), width=3)[0]

    def __call__(self, t: Times, order: int = 0) -> Union[Rotation, np.ndarray]:
        """Evaluate the orientation (``order=0``) or the ``order``-th body angular rate.

        ``c(t)`` is the orientation as a ``Rotation``: a single one for a scalar ``t``, a stacked
        one for an array (an N-d ``t`` is flattened). ``c(t, 1)`` is the body angular velocity
        Ω (rad/s), ``c(t, 2)`` the angular acceleration Ω̇ (rad/s²) and ``c(t, 3)`` the angular
        jerk Ω̈ (rad/s³), as :meth:`angular_velocity`, :meth:`angular_acceleration` and
        :meth:`angular_jerk` give them in the body frame.

        Parameters
        ----------
        t : float or array_like
            Times, in the curve's time unit: a scalar or an array of any shape. Inside
            :attr:`~quatcurve.Curve.domain` unless the curve was built with an ``extrapolate``
            other than ``'raise'``.
        order : int, optional
            0 (default) for the orientation, 1, 2 or 3 for a body angular rate.

        Returns
        -------
        scipy.spatial.transform.Rotation or ndarray
            ``order=0``: the orientations (``len(t.ravel())`` of them for an array ``t``).
            Otherwise the rate, shape ``t.shape + (3,)``, in rad/s^order.

        Raises
        ------
        ValueError
            If a time is not finite, or lies outside the domain of a curve built with
            ``extrapolate='raise'``; the message names the first one, ``t[i]`` (``t[i, j]`` for an
            N-d ``t``). Also for an empty ``t``. If ``order`` is not 0..3 (a ``TypeError`` if it is
            not an integer).
        TypeError
            If ``t`` is not numeric.

        See Also
        --------
        quatcurve.Curve.kinematics : The orientation and all rates up to an order in one pass.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> c = qc.PiecewiseSlerp([0, 2], R.from_rotvec([[0, 0, 0], [1, 0, 0]]))
        >>> c(0.5).as_rotvec().round(12)
        array([0.25, 0.  , 0.  ])
        >>> c([0.5, 1.0], 1).round(12)
        array([[0.5, 0. , 0. ],
               [0.5, 0. , 0. ]])
        """
        if t.__class__ is float and order.__class__ is int and 0 <= order <= 3:  # one time (the commonest call)
            if order == 0:
                return as_single_rotation(self._native.eval_at(t, False, True))
            return self._native.derivative_at(t, order, False)
        order = as_order(order)
        if order == 0:
            q, scalar = self._run(self._native.eval, t, False)
            return as_rotation(q if scalar else q.reshape(-1, 4))
        return self._run(self._native.derivative, t, order, False, width=3)[0]  # (body frame)

    def as_quat(self, t: Times, scalar_first: bool = False) -> np.ndarray:
        """Evaluate the unit quaternions q(t) as an array.

        The sign is the curve's own (continuous in t), not scipy's canonical one (``c(t)``, a
        ``Rotation``, may flip it).

        Parameters
        ----------
        t : float or array_like
            Times, in the curve's time unit: a scalar or an array of any shape. Inside
            :attr:`~quatcurve.Curve.domain` unless the curve was built with an ``extrapolate``
            other than ``'raise'``.
        scalar_first : bool, optional
            Return ``(w, x, y, z)`` instead of the default scalar-last ``(x, y, z, w)``.

        Returns
        -------
        ndarray
            Shape ``t.shape + (4,)``.

        Raises
        ------
        ValueError
            If a time is not finite, or lies outside the domain of a curve built with
            ``extrapolate='raise'``; the message names the first one, ``t[i]`` (``t[i, j]`` for
            an N-d ``t``). Also for an empty ``t``.
        TypeError
            If ``t`` is not numeric.
        TypeError
            If ``scalar_first`` is not a bool.

        Examples
        --------
        >>> import quatcurve as qc
        >>> c = qc.Bezier([[0, 0, 0, 1], [0, 0, 1, 0]])
        >>> c.as_quat(0.5, scalar_first=True).round(6)
        array([0.707107, 0.      , 0.      , 0.707107])
        """
        if t.__class__ is float:  # one time: straight to the core
            return self._native.eval_at(t, as_flag(scalar_first, "scalar_first"))
        return self._run(self._native.eval, t, as_flag(scalar_first, "scalar_first"))[0]

    def angular_velocity(self, t: Times, frame: str = "body") -> np.ndarray:
        """Evaluate the angular velocity Ω (rad/s).

        ``Ω = 2 q⁻¹ q'`` in the body frame; ``frame="world"`` gives ``R(q) Ω``.

        Parameters
        ----------
        t : float or array_like
            Times, in the curve's time unit: a scalar or an array of any shape. Inside
            :attr:`~quatcurve.Curve.domain` unless the curve was built with an ``extrapolate``
            other than ``'raise'``.
        frame : {'body', 'world'}, optional
            Frame of the returned vectors: ``'body'`` (default, as scipy's ``RotationSpline``)
            or ``'world'``.

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``, rad per time unit.

        Raises
        ------
        ValueError
            If a time is not finite, or lies outside the domain of a curve built with
            ``extrapolate='raise'``; the message names the first one, ``t[i]`` (``t[i, j]`` for an
            N-d ``t``). Also for an empty ``t``. If ``frame`` is not ``'body'`` or ``'world'``.
        TypeError
            If ``t`` is not numeric.

        See Also
        --------
        quatcurve.Curve.angular_acceleration : Ω̇ (rad/s²).
        quatcurve.Curve.angular_jerk : Ω̈ (rad/s³).
        quatcurve.Curve.kinematics : The orientation and all rates in one pass.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> c = qc.PiecewiseSlerp([0, 1], R.from_rotvec([[0, 0, 0], [0, 0, 3]]))
        >>> c.angular_velocity(0.5, frame="world").round(12)
        array([0., 0., 3.])
        """
        return self._rate(t, 1, frame)

    def angular_acceleration(self, t: Times, frame: str = "body") -> np.ndarray:
        """Evaluate the angular acceleration Ω̇ (rad/s²).

        The time derivative of the body angular velocity; ``frame="world"`` gives ``R(q) Ω̇``
        (the derivative of the world angular velocity, since ``d/dt(R Ω) = R Ω̇``).

        Parameters
        ----------
        t : float or array_like
            Times, in the curve's time unit: a scalar or an array of any shape. Inside
            :attr:`~quatcurve.Curve.domain` unless the curve was built with an ``extrapolate``
            other than ``'raise'``.
        frame : {'body', 'world'}, optional
            Frame of the returned vectors: ``'body'`` (default, as scipy's ``RotationSpline``)
            or ``'world'``.

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``, rad per time unit squared.

        Raises
        ------
        ValueError
            If a time is not finite, or lies outside the domain of a curve built with
            ``extrapolate='raise'``; the message names the first one, ``t[i]`` (``t[i, j]`` for an
            N-d ``t``). Also for an empty ``t``. If ``frame`` is not ``'body'`` or ``'world'``.
        TypeError
            If ``t`` is not numeric.

        See Also
        --------
        quatcurve.Curve.angular_velocity : Ω (rad/s).
        quatcurve.Curve.angular_jerk : Ω̈ (rad/s³).
        quatcurve.Curve.kinematics : The orientation and all rates in one pass.

        Examples
        --------
        A quadratic Bézier about z whose angle is ``t²`` has a constant Ω̇ = 2 rad/s²:

        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> c = qc.Bezier(R.from_rotvec([[0, 0, 0], [0, 0, 0], [0, 0, 1]]))
        >>> c.angular_acceleration(0.3).round(12)
        array([0., 0., 2.])
        """
        return self._rate(t, 2, frame)

    def angular_jerk(self, t: Times, frame: str = "body") -> np.ndarray:
        """Evaluate the angular jerk Ω̈ (rad/s³).

        The second time derivative of the body angular velocity; ``frame="world"`` gives
        ``R(q)(Ω̈ + Ω × Ω̇)``, the second derivative of the world angular velocity.

        Parameters
        ----------
        t : float or array_like
            Times, in the curve's time unit: a scalar or an array of any shape. Inside
            :attr:`~quatcurve.Curve.domain` unless the curve was built with an ``extrapolate``
            other than ``'raise'``.
        frame : {'body', 'world'}, optional
            Frame of the returned vectors: ``'body'`` (default, as scipy's ``RotationSpline``)
            or ``'world'``.

        Returns
        -------
        ndarray
            Shape ``t.shape + (3,)``, rad per time unit cubed.

        Raises
        ------
        ValueError
            If a time is not finite, or lies outside the domain of a curve built with
            ``extrapolate='raise'``; the message names the first one, ``t[i]`` (``t[i, j]`` for an
            N-d ``t``). Also for an empty ``t``. If ``frame`` is not ``'body'`` or ``'world'``.
        TypeError
            If ``t`` is not numeric.

        See Also
        --------
        quatcurve.Curve.angular_velocity : Ω (rad/s).
        quatcurve.Curve.angular_acceleration : Ω̇ (rad/s²).
        quatcurve.Curve.kinematics : The orientation and all rates in one pass.

        Examples
        --------
        A cubic Bézier about z whose angle is ``t³`` has a constant Ω̈ = 6 rad/s³:

        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> c = qc.Bezier(R.from_rotvec([[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 1]]))
        >>> c.angular_jerk(0.5).round(12)
        array([0., 0., 6.])
        """
        return self._rate(t, 3, frame)

    def quat_derivative(self, t: Times, order: int = 1, scalar_first: bool = False) -> np.ndarray:
        """Evaluate ``d^k q / dt^k``, the derivatives of the unit quaternion itself.

        ``q' = q ω`` with ``ω = Ω/2`` (quaternion product, Ω the body angular velocity),
        ``q'' = q (ω² + ω̇)`` and so on; useful to compare with other quaternion libraries. For
        physical rates use :meth:`angular_velocity` and its siblings instead.

        Parameters
        ----------
        t : float or array_like
            Times, in the curve's time unit: a scalar or an array of any shape. Inside
            :attr:`~quatcurve.Curve.domain` unless the curve was built with an ``extrapolate``
            other than ``'raise'``.
        order : int, optional
            The derivative order k, 0..3 (default 1; 0 gives q itself).
        scalar_first : bool, optional
            Return ``(w, x, y, z)`` instead of the default scalar-last ``(x, y, z, w)``.

        Returns
        -------
        ndarray
            Shape ``t.shape + (4,)``, per time unit to the k.

        Raises
        ------
        ValueError
            If a time is not finite, or lies outside the domain of a curve built with
            ``extrapolate='raise'``; the message names the first one, ``t[i]`` (``t[i, j]`` for an
            N-d ``t``). Also for an empty ``t``. If ``order`` is not 0..3 (a ``TypeError`` if it is
            not an integer).
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        A turn about z at 2 rad/s: at angle 0, ``q = (0, 0, sin(θ/2), cos(θ/2))`` has
        ``q' = (0, 0, cos(0)·θ'/2, 0) = (0, 0, 1, 0)``:

        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> c = qc.PiecewiseSlerp([0, 1], R.from_rotvec([[0, 0, 0], [0, 0, 2]]))
        >>> c.quat_derivative(0.0, 1).round(12)
        array([0., 0., 1., 0.])
        """
        order = as_order(order)
        return self._run(self._native.quat_derivative, t, order, as_flag(scalar_first, "scalar_first"))[0]

    def kinematics(
        self, t: Times, order: int = 2, frame: str = "body", scalar_first: bool = False
    ) -> Kinematics:
        """Evaluate the orientation and the angular rates up to ``order`` in one pass.

        Faster than separate calls (one span search and one product of exponentials per time).

        Parameters
        ----------
        t : float or array_like
            Times, in the curve's time unit: a scalar or an array of any shape. Inside
            :attr:`~quatcurve.Curve.domain` unless the curve was built with an ``extrapolate``
            other than ``'raise'``.
        order : int, optional
            The highest rate returned, 0..3 (default 2: Ω and Ω̇); the fields beyond it are
            ``None``.
        frame : {'body', 'world'}, optional
            Frame of the returned vectors: ``'body'`` (default, as scipy's ``RotationSpline``)
            or ``'world'``.
        scalar_first : bool, optional
            Return the quaternions ``(w, x, y, z)`` instead of scalar-last ``(x, y, z, w)``.

        Returns
        -------
        Kinematics
            A :class:`quatcurve.Kinematics`: ``q`` (``t.shape + (4,)``), ``omega`` (rad/s),
            ``alpha`` (rad/s²), ``jerk`` (rad/s³), each ``t.shape + (3,)`` or ``None``.

        Raises
        ------
        ValueError
            If a time is not finite, or lies outside the domain of a curve built with
            ``extrapolate='raise'``; the message names the first one, ``t[i]`` (``t[i, j]`` for an
            N-d ``t``). Also for an empty ``t``. If ``order`` is not 0..3 or ``frame`` is not
            ``'body'`` or ``'world'``.
        TypeError
            If ``t`` is not numeric.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> c = qc.BSpline(R.from_rotvec([[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]]))
        >>> k = c.kinematics([0.5, 1.0, 2.5], order=2)
        >>> k.q.shape, k.omega.shape, k.alpha.shape, k.jerk
        ((3, 4), (3, 3), (3, 3), None)
        >>> bool(np.allclose(k.omega, c.angular_velocity([0.5, 1.0, 2.5])))
        True
        """
        order = as_order(order)
        parts = self._run(self._native.kinematics, t, order, as_world(frame), as_flag(scalar_first, "scalar_first"),
                          width=4 + 3 * min(order, 3))[0]
        return Kinematics(*parts)


    def jacobian(self, t: Times, order: int = 2, sparse: bool = False) -> Any:
        """Compute the derivatives of the curve with respect to its control rotations.

        Each active control rotation is perturbed locally, ``q_i ← q_i · exp(δ_i/2)`` (δ_i a
        physical rotation vector, body side, rad); the result holds, at each time, the
        derivatives of the rotation (θ, the body rotation vector of the change of q(t)) and of
        the angular rates with respect to each δ_i. Used by fitting and optimisation
        (Gauss–Newton, Levenberg–Marquardt) on the control rotations.

        Only cumulative curves have it; the baselines of :mod:`quatcurve.baselines` raise
        ``ValueError``.

        Parameters
        ----------
        t : float or array_like
            Times, in the curve's time unit: a scalar or an array of any shape. Inside
            :attr:`~quatcurve.Curve.domain` unless the curve was built with an ``extrapolate``
            other than ``'raise'``.
        order : int, optional
            The highest rate differentiated (default 2): 0..3 in the local form, 0..2 in the
            global form. The blocks hold ``order + 1`` derivatives (θ, Ω, Ω̇, Ω̈).
        sparse : bool, optional
            Return the whole Jacobian as one sparse matrix (below) instead of
            ``(indices, blocks)``.

        Returns
        -------
        indices : ndarray of int
            ``sparse=False``. For a scalar ``t``: shape ``(m,)``, the active control indices.
            For ``t`` an array of shape ``S`` (one native call): shape ``S + (k,)`` with the
            same ``k`` at every time, the most controls any time has active; where fewer are
            (a Bézier curve of degree ≥ 5 at its ends) the range is widened to neighbouring
            controls with zero blocks (their exact derivative), so a scalar time may give fewer
            than ``k``. For uniform B-splines the indices count the phantom end rotations too.
        blocks : ndarray
            ``sparse=False``. Shape ``(m, order + 1, 3, 3)`` for a scalar ``t``,
            ``S + (k, order + 1, 3, 3)`` for an array: ``blocks[a, 0] = ∂θ/∂δ``
            (dimensionless), ``blocks[a, 1] = ∂Ω/∂δ`` (1/s), ``blocks[a, 2] = ∂Ω̇/∂δ`` (1/s²)
            and, local form only, ``blocks[a, 3] = ∂Ω̈/∂δ`` (1/s³), for control ``indices[a]``.
        jacobian : scipy.sparse.csr_array
            ``sparse=True`` (instead of the two above). Shape
            ``(N·(order + 1)·3, 3·n_controls)``, N = ``t.size`` (times in C order), n_controls
            the number of control rotations the indices run over. Row
            ``(p·(order + 1) + d)·3 + i`` is ∂(component i of derivative d at time p)/∂δ
            (d = 0: θ, 1: Ω, 2: Ω̇, 3: Ω̈); column ``3·c + j`` is component j of δ_c. Each row
            stores ``3k`` entries (widened ones as explicit zeros).

        Raises
        ------
        ValueError
            If a time is not finite, or lies outside the domain of a curve built with
            ``extrapolate='raise'``; the message names the first one, ``t[i]`` (``t[i, j]`` for an
            N-d ``t``). Also for an empty ``t``. If ``order`` is out of range (``TypeError`` if not
            an integer), or the curve has no control-rotation Jacobian (the baselines).
        TypeError
            If ``t`` is not numeric.
        MemoryError
            If the result would need more than the free memory (checked before allocating).

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> ctrl = R.from_rotvec([[0.1 * i, 0, 0.2] for i in range(6)])
        >>> c = qc.BSpline(ctrl, knots=[0, 0, 0, 0, 1, 2, 3, 3, 3, 3])
        >>> idx, blocks = c.jacobian(1.5, 2)
        >>> idx.tolist(), blocks.shape
        ([1, 2, 3, 4], (4, 3, 3, 3))

        The blocks are true derivatives: perturbing control 2 by a small δ changes Ω(1.5) by
        about ``blocks[1, 1] @ δ``:

        >>> d = np.array([0.0, 1e-6, 0.0])
        >>> moved = ctrl.as_quat()
        >>> moved[2] = (ctrl[2] * R.from_rotvec(d)).as_quat()
        >>> c2 = qc.BSpline(moved, knots=[0, 0, 0, 0, 1, 2, 3, 3, 3, 3])
        >>> fd = (c2.angular_velocity(1.5) - c.angular_velocity(1.5)) / 1e-6
        >>> bool(np.allclose(fd, blocks[1, 1] @ [0, 1, 0], atol=1e-5))
        True

        Many times at once, and the sparse form:

        >>> idx, blocks = c.jacobian(np.array([[0.5, 1.5, 2.5]]), 2)
        >>> idx.shape, blocks.shape, idx[0, 1].tolist()
        ((1, 3, 4), (1, 3, 4, 3, 3, 3), [1, 2, 3, 4])
        >>> c.jacobian([0.5, 1.5], 1, sparse=True).shape   # 2 times · 2 derivatives · 3 rows, 6 controls · 3
        (12, 18)
        """
        order = as_int(order, "order")
        sparse = as_flag(sparse, "sparse")
        scalar = not isinstance(t, (list, tuple, np.ndarray)) or (isinstance(t, np.ndarray) and t.ndim == 0)
        if scalar and not sparse:  # one time: the single-time result (and checks) as ever
            return self._native.jacobian(as_real(t, "t"), order)
        k, n_controls = self._native.jacobian_shape()  # (also: ValueError for curves without Jacobians)
        per = min(max(order, 0), 3) + 1  # (the core refuses other orders)
        size = t.size if isinstance(t, np.ndarray) else None
        if size is not None:  # before as_eval_times may copy t
            check_alloc(8 * size * (per * 9 * k + 1), "jacobian: {} blocks of 3x3 at each of {} times", per * k, size)
        ts, _ = as_eval_times(t)
        check_alloc(8 * ts.size * per * 9 * k, "jacobian: {} blocks of 3x3 at each of {} times", per * k, ts.size)
        try:
            idx, blocks = self._native.jacobian_many(ts, order)
        except ValueError as e:
            raise reindex_t_error(e, ts.shape) from None
        if not sparse:
            return idx, blocks
        return _sparse_jacobian(idx.reshape(ts.size, k), blocks.reshape(ts.size, k, per, 3, 3), n_controls)


def _sparse_jacobian(idx: np.ndarray, blocks: np.ndarray, n_controls: int) -> Any:
    """The CSR matrix of :meth:`Curve.jacobian` from ``idx`` (N, k) and ``blocks``
    (N, k, order + 1, 3, 3): row ``(p, d, i)``, column ``(c, j)`` (C order)."""
    import scipy.sparse as sp

    n, k, per = blocks.shape[:3]
    nnz = n * per * 3 * k * 3
    check_alloc(8 * 3 * nnz, "jacobian: {} stored entries of the sparse matrix", nnz)
    data = blocks.transpose(0, 2, 3, 1, 4).reshape(-1)  # (p, d, i, a, j)
    cols = (3 * idx[:, None, None, :, None] + np.arange(3)).astype(np.int64)
    cols = np.broadcast_to(cols, (n, per, 3, k, 3)).reshape(-1)
    indptr = np.arange(0, nnz + 1, 3 * k, dtype=np.int64)
    make = getattr(sp, "csr_array", None) or sp.csr_matrix  # (csr_array since scipy 1.8)
    return make((data, cols, indptr), shape=(n * per * 3, 3 * n_controls))


FORMS = ("local", "global")
EXTRAPOLATE = ("raise", "clamp", "extend", "wrap")


def _options(form: Any, extrapolate: Any, keep_signs: Any) -> Dict[str, Any]:
    """The construction options every cumulative constructor takes, checked, as the native
    functions' keyword arguments."""
    return {"form": as_choice(form, "form", FORMS), "extrapolate": as_choice(extrapolate, "extrapolate", EXTRAPOLATE),
            "keep_signs": as_flag(keep_signs, "keep_signs")}




def _form_not_frame(make: F) -> F:
    """Wraps a constructor so that ``frame=`` (the word for the frame of returned rates) is
    refused with a ``TypeError`` that names ``form=``, the construction form's keyword."""

    @functools.wraps(make)
    def checked(*args: Any, **kwargs: Any) -> Any:
        if "frame" in kwargs:
            raise TypeError(
                f"{make.__qualname__.replace('.__init__', '')}() got frame={kwargs['frame']!r}: frame only names the frame of returned "
                "rates ('body' or 'world'); the construction form is form='local' or form='global'"
            )
        return make(*args, **kwargs)

    return checked  # type: ignore[return-value]
