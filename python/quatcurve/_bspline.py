"""B-spline quaternion curves (paper §5.3): control rotations on knots, keyframe interpolation,
least-squares fitting, and the piecewise slerp (the order-2 B-spline, paper §4.1)."""

from __future__ import annotations

import numbers
from typing import Any, NamedTuple, Optional, Tuple, Union

import numpy as np
from scipy.spatial.transform import Rotation

from . import _native
from ._convert import _numeric, as_choice, as_count, as_flag, as_keyframes, as_points, as_quats, as_real, as_times, as_vec3
from ._curve import Curve, _form_not_frame, _options

__all__ = ["BSpline", "PiecewiseSlerp", "FitReport", "MinimumEnergyReport", "ConvergenceError"]

ConvergenceError = _native.ConvergenceError
ConvergenceError.__doc__ = """An iterative solver stopped before its tolerance (a ``ValueError``).

    Raised by :meth:`quatcurve.BSpline.fit` (and :meth:`quatcurve.RigidMotion.fit`) when
    ``max_iterations`` is reached before ``tolerance`` and ``allow_unconverged`` is False, and by
    :meth:`quatcurve.BSpline.minimum_energy` when the keyframes are not met to the tolerance.
    Being a ``ValueError``, ``except ValueError`` catches it too.

    Attributes
    ----------
    report : FitReport or MinimumEnergyReport
        Where the solver stopped: from :meth:`quatcurve.BSpline.fit` the
        :class:`quatcurve.FitReport` of the last iterate (``converged`` False), from
        :meth:`quatcurve.BSpline.minimum_energy` the :class:`quatcurve.MinimumEnergyReport` of the
        attempt that ended with the least energy.

    See Also
    --------
    quatcurve.FitReport : A fit's report.
    quatcurve.MinimumEnergyReport : A minimum-energy solve's report.

    Examples
    --------
    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> t = np.linspace(0, 2, 50)
    >>> y = R.from_rotvec(np.c_[np.sin(t), t, 0 * t])
    >>> try:
    ...     qc.BSpline.fit(t, y, num_control=8, max_iterations=1)
    ... except qc.ConvergenceError as e:
    ...     print(e.report.converged, e.report.iterations)
    False 1
    >>> issubclass(qc.ConvergenceError, ValueError)
    True
    """
__test__ = {"ConvergenceError": ConvergenceError.__doc__}  # (the native type's docstring: doctest would not find it)

ArrayLike = Any


class FitReport(NamedTuple):
    """What :meth:`quatcurve.BSpline.fit` did: iterations, convergence, residuals and smoothing.

    A named tuple; the fields below read as attributes (``report.converged``) and unpack.

    Parameters
    ----------
    iterations : int
        Levenberg–Marquardt steps, and with ``smoothing="auto"`` the Gauss–Newton rounds that
        chose λ.
    converged : bool
        Whether the iteration reached ``tolerance`` (False only with ``allow_unconverged=True``
        or on :attr:`quatcurve.ConvergenceError.report`).
    cost : float
        The final cost minimised (the robust one with a ``loss``).
    rms_orientation : float
        RMS orientation residual (rad), weighted, plain squares.
    rms_angular_velocity : float
        RMS angular velocity residual (rad/s), after the bias; 0 without gyro samples.
    gyro_bias : ndarray, shape (3,)
        The estimated gyro bias (rad/s, body frame); zeros unless ``estimate_gyro_bias``.
    smoothing : float
        The λ used: given or chosen (s³ for the acceleration energy).
    effective_dof : float
        ``tr H``, the trace of the hat matrix linearised at the result; the number of scalar
        unknowns at λ = 0.
    gcv : float
        The generalised cross-validation score ``m·RSS/(m − tr H)²`` there; ``inf`` when
        ``m <= tr H``.

    See Also
    --------
    quatcurve.BSpline.fit : What returns it.
    quatcurve.MotionFitReport : A rigid motion fit's report, which wraps one.

    Examples
    --------
    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> t = np.linspace(0, 2, 100)
    >>> c, rep = qc.BSpline.fit(t, R.from_rotvec(np.c_[np.sin(t), t, 0 * t]), num_control=6)
    >>> rep.converged, rep.effective_dof   # 6 controls of 3 unknowns each
    (True, 18.0)
    >>> bool(rep.rms_orientation < 1e-3), rep.gyro_bias
    (True, array([0., 0., 0.]))
    """

    iterations: int
    converged: bool
    cost: float
    rms_orientation: float
    rms_angular_velocity: float
    gyro_bias: np.ndarray
    smoothing: float
    effective_dof: float
    gcv: float


def _fit_report(stats: tuple) -> FitReport:
    return FitReport(*stats[:5], np.array(stats[5], dtype=np.float64), *stats[6:9])


def _smoothing(smoothing: Any) -> Tuple[float, bool]:
    """``(λ, auto)`` from :meth:`BSpline.fit`'s ``smoothing``: a real ``>= 0`` or ``"auto"``."""
    if isinstance(smoothing, str):
        if smoothing != "auto":
            raise ValueError(f"smoothing must be a number >= 0 or 'auto', got {smoothing!r:.40}")
        return 0.0, True
    if isinstance(smoothing, (bool, np.bool_)) or not isinstance(smoothing, (numbers.Real, np.ndarray)):
        raise TypeError(f"smoothing must be a number >= 0 or 'auto', got {type(smoothing).__name__}")
    return as_real(smoothing, "smoothing", 0.0), False


class MinimumEnergyReport(NamedTuple):
    """What :meth:`quatcurve.BSpline.minimum_energy` did: the energy reached and how.

    A named tuple; the fields below read as attributes and unpack.

    Parameters
    ----------
    energy : float
        The energy reached, the Gauss–Legendre sum minimised: rad²/s³ for the acceleration,
        (N·m)²·s for the torque.
    start_energy : float
        The same sum for the start (interpolation's curve).
    iterations : int
        SQP iterations, all starts together.
    keyframe_error : float
        The largest keyframe error (rad).
    rate_error : float
        The largest clamped-end rate error (rad/s).
    starts : int
        The number of starts solved from (2 for the torque on open curves: interpolation's
        curve and the cumulative Hermite spline with the same ends).
    chosen_start : int
        The start whose result is returned (0 interpolation's, 1 Hermite's: the lower energy).
    merged_starts : int
        Starts stopped early because they came within 3e-3 rad of an earlier start's optimum in
        every control (that optimum is then their result).

    See Also
    --------
    quatcurve.BSpline.minimum_energy : What returns it.

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 0, 2.5]])
    >>> c, rep = qc.BSpline.minimum_energy([0, 1, 2.5, 3], keys, return_info=True)
    >>> bool(rep.energy < rep.start_energy), bool(rep.keyframe_error < 1e-12), rep.starts
    (True, True, 1)
    """

    energy: float
    start_energy: float
    iterations: int
    keyframe_error: float
    rate_error: float
    starts: int
    chosen_start: int
    merged_starts: int


def _end(cond: Any, name: str) -> Tuple[str, list]:
    """``"natural"`` | ``"periodic"`` | ``("clamped", ω)`` | ω (a 3-vector, rad/s: clamped)."""
    if isinstance(cond, str):
        if cond not in ("natural", "periodic"):
            raise ValueError(f"{name} must be 'natural', 'periodic', ('clamped', omega) or omega, got {cond!r}")
        return cond, [0.0, 0.0, 0.0]
    if isinstance(cond, (tuple, list)) and cond and isinstance(cond[0], str):
        if cond[0] != "clamped" or len(cond) != 2:
            raise ValueError(f"{name} must be 'natural', 'periodic', ('clamped', omega) or omega, got {cond!r:.60}")
        cond = cond[1]
    return "clamped", [float(x) for x in as_vec3(cond, name)]


def _iterations(value: Any) -> int:
    """``max_iterations``: a count of at least 1."""
    n = as_count(value, "max_iterations")
    if n < 1:
        raise ValueError("max_iterations = 0 is out of range (must be >= 1)")
    return n


def _weights(weights: Any, n: int) -> np.ndarray:
    """Sample weights: shape ``(n,)``, finite, non-negative, not all zero (``ValueError`` naming
    ``weights[i]``)."""
    w = _numeric(weights, "weights")
    if w.shape != (n,):
        raise ValueError(f"weights must have shape ({n},) (one per sample), got {w.shape}")
    bad = ~np.isfinite(w)
    if bad.any():
        raise ValueError(f"weights[{int(np.argmax(bad))}] is not finite (NaN or infinity)")
    if (w < 0).any():
        i = int(np.argmax(w < 0))
        raise ValueError(f"weights[{i}] = {float(w[i])!r} is negative")
    if not (w > 0).any():
        raise ValueError("weights are all zero: at least one sample must count")
    return np.ascontiguousarray(w)


def _used_signs(q: np.ndarray, kwargs: Any) -> Rotation:
    """The control quaternions ``q`` (scalar-last) with the signs the core uses: as given with
    ``keep_signs``, else each flipped to ``q_{i−1} · q_i ≥ 0`` with its (flipped) predecessor."""
    if not kwargs.get("keep_signs", False) and len(q) > 1:
        flip = np.where(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0, -1.0, 1.0)
        q = q * np.concatenate([[1.0], np.cumprod(flip)])[:, None]
    return Rotation.from_quat(q)


def _wrap_bspline(native: Any, controls: np.ndarray, knots: np.ndarray, order: int, opts: dict, t0: float = 0.0) -> "BSpline":
    """A :class:`BSpline` around a solved native curve (``knots`` measured from ``t0``); pickling
    replays ``BSpline(controls, order, knots, t0=t0, keep_signs=True)``."""
    obj = BSpline.__new__(BSpline)
    obj.order = order
    origin = {"t0": float(t0)} if t0 != 0.0 else {}
    Curve.__init__(obj, native, (controls,), {"order": order, "knots": knots, **origin, **opts, "keep_signs": True})
    return obj


class BSpline(Curve):
    """B-spline quaternion curve of ``order`` k (degree k − 1) on control rotations (paper §5.3).

    The cumulative B-spline ``q(t) = q_0 Π exp(ω_i B̃_{i,k}(t))``, ``ω_i = log(q_{i−1}⁻¹ q_i)``,
    with ``B̃_{i,k} = Σ_{j≥i} B_{j,k}`` the cumulative basis (paper appendix). It is
    C^{k−2}; moving one control rotation changes the curve only on k knot spans. The control
    rotations are not on the curve (except at clamped ends): to pass through keyframes use
    :meth:`interpolate`, to fit noisy samples :meth:`fit`, for the smoothest curve through
    keyframes :meth:`minimum_energy`.

    ``knots=None`` (default): uniform knots, control rotation ``i`` at ``t0 + i·dt``, phantom
    end rotations (``q_{−1} = q_0 q_1⁻¹ q_0`` for the cubic) so the curve starts at
    ``rotations[0]`` and ends at ``rotations[-1]``; domain ``[t0, t0 + (n − 1)·dt]`` for n
    rotations. With ``knots`` (``len(rotations) + order`` non-decreasing values, measured from the
    time ``t0``, default 0) the domain is ``t0 + [knots[order − 1], knots[n]]``.

    Parameters
    ----------
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
        The n control rotations (at least 2 for uniform knots, at least ``order`` with ``knots``): a
        ``Rotation`` or quaternions (scalar-last unless ``scalar_first``), finite and non-zero
        (normalised).
    order : int, optional
        The order k, 2..16 (default 4, cubic). Order 2 is the piecewise slerp.
    knots : array_like, shape (n + order,), optional
        Non-decreasing knots, measured from ``t0``; ``None`` (default): uniform, as above.
    t0 : float, optional
        The time of control rotation 0 (uniform knots), or the origin the knots are measured
        from; default 0.
    dt : float, optional
        The uniform knot spacing (``> 0``, finite), default 1; ignored with ``knots``.
    form : {'local', 'global'}, optional
        The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
        ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
        reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
        frame of returned rates (``frame=`` here raises ``TypeError``).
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
    order : int
        The order k.
    controls : scipy.spatial.transform.Rotation
        The control rotations (:attr:`controls`).
    knots : ndarray or None
        The knots as times, ``None`` for uniform knots (:attr:`knots`).

    Raises
    ------
    ValueError
        If a quaternion is not finite or is zero, a shape or count is wrong, times are not finite or
        not increasing, or an option is not one of its choices; the message names the argument and
        the first offending index. Also if ``order`` is outside 2..16, ``knots`` has not
        ``n + order`` values or decreases, or ``dt`` is not positive.
    TypeError
        If an argument has the wrong type (a flag that is not a bool, a count that is not an
        integer), or ``frame=`` is given (the construction form is ``form=``).

    See Also
    --------
    quatcurve.BSpline.interpolate : The B-spline through keyframes.
    quatcurve.BSpline.fit : The least-squares B-spline through noisy samples.
    quatcurve.BSpline.minimum_energy : The least-energy B-spline through keyframes.
    quatcurve.baselines.SchlagBSpline : Schlag's slerp de Boor B-spline, for comparison.

    Notes
    -----
    Far-off absolute times (Unix seconds, about 1.4·10⁹ s, where doubles are 0.24 µs apart) lose
    nothing: :meth:`interpolate`, :meth:`fit` and :meth:`minimum_energy` solve on the times
    relative to the first one and keep it as the curve's ``t0``, so the curve is the one built on
    relative times (to the bit), evaluated at the same instants (``t − t0`` is exact for times
    within a factor of two of ``t0``).

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0.2 * i, 0, 0.1] for i in range(5)])
    >>> qc.BSpline(keys, dt=0.5).domain
    (0.0, 2.0)
    >>> c = qc.BSpline(keys, order=4, knots=[0, 0, 0, 0, 0.7, 2, 2, 2, 2])
    >>> c.domain, bool(abs((c(2.0) * keys[4].inv()).magnitude()) < 1e-12)   # ends at the last control
    ((0.0, 2.0), True)

    About one axis a uniform cubic B-spline is the scalar one: at a knot,
    ``θ = (θ_{i−1} + 4 θ_i + θ_{i+1})/6``:

    >>> c = qc.BSpline(R.from_rotvec([[0, 0, 0], [0, 0, 0.6], [0, 0, 0.6], [0, 0, 1.5]]))
    >>> round(float(c(1.0).as_rotvec()[2]), 12)   # (0 + 4·0.6 + 0.6)/6
    0.5
    """

    @_form_not_frame
    def __init__(
        self,
        rotations: Union[Rotation, ArrayLike],
        order: int = 4,
        knots: Optional[ArrayLike] = None,
        *,
        t0: float = 0.0,
        dt: float = 1.0,
        form: str = "local",
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        q = as_quats(rotations, "rotations", scalar_first)
        order = as_count(order, "order")
        opts = _options(form, extrapolate, keep_signs)
        if knots is None:
            t0f, dtf = as_real(t0, "t0"), as_real(dt, "dt")  # the core reports a bad t0 as dt
            native = _native.bspline_uniform(q, order, t0f, dtf, **opts)
            kwargs = {"order": order, "t0": t0f, "dt": dtf, **opts}
        else:
            k, t0f = as_times(knots, "knots"), as_real(t0, "t0")
            native = _native.bspline_knots(q, order, k, t0f, **opts)
            kwargs = {"order": order, "knots": k, **({"t0": t0f} if t0f != 0.0 else {}), **opts}
        self.order = order
        super().__init__(native, (q,), kwargs)

    @property
    def controls(self) -> Rotation:
        """The control rotations ``q_0 … q_n``, as a ``Rotation``.

        Those given to the constructor (with uniform knots, without the phantom end rotations it
        adds) or found by :meth:`interpolate`, :meth:`fit` or :meth:`minimum_energy`. The rows of
        :func:`quatcurve.dynamics.energy_gradient` and the indices of
        :meth:`~quatcurve.Curve.jacobian` (explicit knots) are these controls, with the signs
        the curve uses (each aligned with its predecessor unless built with ``keep_signs``), so
        ``BSpline(c.controls, c.order, c.knots, form=..., keep_signs=True)`` is the same curve.

        Examples
        --------
        A gradient step on the controls of a curve through keyframes lowers its energy:

        >>> import quatcurve as qc
        >>> from quatcurve.dynamics import acceleration_energy, energy_gradient
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0.6, 0, 0], [0.6, 0.8, 0], [0, 1, 0.5], [0, 1, 1.5]])
        >>> c = qc.BSpline.interpolate([0, 1, 2, 3, 4], keys)
        >>> moved = c.controls * R.from_rotvec(-1e-3 * energy_gradient(c))   # q_i Exp(-s g_i)
        >>> bool(acceleration_energy(qc.BSpline(moved, c.order, c.knots)) < acceleration_energy(c))
        True
        """
        return _used_signs(self._args[0], self._kwargs)

    @property
    def knots(self) -> Optional[np.ndarray]:
        """The knots as times, ``len(controls) + order`` non-decreasing values (``None``: uniform).

        Those given plus ``t0``, or those of :meth:`interpolate`, :meth:`fit` and
        :meth:`minimum_energy`, whose knots are measured from the first time and come back as
        times (rounded once). Uniform knots (``t0``, ``dt`` and phantom ends, see the class docs)
        give ``None``.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1], [1, 1, 1]])
        >>> qc.BSpline.interpolate([10, 11, 12.5, 13], keys).knots.tolist()
        [10.0, 10.0, 10.0, 10.0, 11.0, 12.5, 13.0, 13.0, 13.0, 13.0]
        >>> qc.BSpline(keys).knots is None
        True
        """
        k = self._kwargs.get("knots")
        return None if k is None else np.asarray(k) + self._kwargs.get("t0", 0.0)

    @classmethod
    @_form_not_frame
    def interpolate(
        cls,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        order: int = 4,
        start: Any = "natural",
        end: Any = "natural",
        *,
        keep_signs: bool = False,
        form: str = "local",
        extrapolate: str = "raise",
        scalar_first: bool = False,
        max_iterations: int = 50,
        tolerance: float = 1e-12,
        return_info: bool = False,
    ) -> Any:
        """The B-spline of ``order`` (3..6) through keyframes ``rotations[j]`` at ``times[j]``.

        The interpolating curve is C^{order−2}: C² for the default cubic. Knots: ``order``-fold
        at the ends, interior knots at the keyframe times (even order) or their midpoints (odd
        order); periodic curves continue the times by the period. Solved by Newton's method on
        the keyframe residuals with the analytic Jacobians (O(n) per iteration) until the
        keyframe error is at most ``tolerance`` rad. Keyframes take the short way between
        neighbours unless ``keep_signs``.

        Parameters
        ----------
        times : array_like, shape (n,)
            Keyframe times, finite and strictly increasing, at least 2. Far-off absolute
            times are solved relative to the first (see :class:`quatcurve.BSpline`).
        rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
            The keyframe rotations, one per time: a ``Rotation`` or quaternions (scalar-last unless
            ``scalar_first``), finite and non-zero (normalised).
        order : int, optional
            The order, 3..6 (default 4, cubic).
        start : str or array_like or tuple, optional
            The end condition at the first keyframe: ``'natural'``
            (default: zero angular acceleration; orders 5–6 also zero jerk), a body angular velocity ω
            (a 3-vector, rad/s) or ``('clamped', ω)`` (orders 5–6 also Ω̇ = 0), or ``'periodic'``
            (given for both ends).
        end : str or array_like or tuple, optional
            The end condition at the last keyframe: ``'natural'``
            (default: zero angular acceleration; orders 5–6 also zero jerk), a body angular velocity ω
            (a 3-vector, rad/s) or ``('clamped', ω)`` (orders 5–6 also Ω̇ = 0), or ``'periodic'``
            (given for both ends).
        keep_signs : bool, optional
            Keep the quaternion signs as given. By default each rotation is sign-aligned with its
            predecessor (``q_{i−1} · q_i ≥ 0``: the shorter way in SO(3)).
        form : {'local', 'global'}, optional
            The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
            ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
            reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
            frame of returned rates (``frame=`` here raises ``TypeError``).
        extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
            What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
            the end orientation with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
            curve repeated with its period (see :class:`quatcurve.Curve`).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
        max_iterations : int, optional
            The most Newton iterations (``>= 1``), default 50.
        tolerance : float, optional
            The keyframe error to reach (rad, ``> 0``), default 1e-12.
        return_info : bool, optional
            Also return ``(iterations, max_keyframe_error)``.

        Returns
        -------
        curve : BSpline
            The interpolating :class:`quatcurve.BSpline`.
        info : tuple of (int, float)
            Only with ``return_info=True``: the Newton iterations and the largest keyframe
            error (rad).

        Raises
        ------
        ValueError
            If the keyframes are bad (see :class:`quatcurve.BSpline`), ``order`` is outside
            3..6, an end condition is not one of the forms above, ``'periodic'`` is given for
            one end only, with an odd order, or with a last keyframe that is not the first
            rotation; if ``max_iterations < 1`` or ``tolerance <= 0``; or if Newton's method
            does not reach ``tolerance`` ("did not converge"; a plain ``ValueError``, not a
            :class:`quatcurve.ConvergenceError`).
        TypeError
            If a flag is not a bool, a count not an integer, or ``frame=`` is given.

        See Also
        --------
        quatcurve.BSpline.minimum_energy : The least-energy curve through the same keyframes.
        quatcurve.HermiteSpline : A local C¹ interpolation.
        quatcurve.RigidMotion.interpolate : The same with positions.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 0, 2.5]])
        >>> c = qc.BSpline.interpolate([0, 1, 2.5, 3], keys)
        >>> float(np.abs((c([0, 1, 2.5, 3]) * keys.inv()).magnitude()).max()) < 1e-12
        True
        >>> float(np.abs(c.angular_acceleration([0.0, 3.0])).max()) < 1e-9   # natural ends
        True

        Clamped ends (body rates, rad/s), and the solver's report:

        >>> c, (iterations, error) = qc.BSpline.interpolate(
        ...     [0, 1, 2.5, 3], keys, start=[0, 0, 1], end=("clamped", [0, 0, 0]), return_info=True)
        >>> c.angular_velocity([0.0, 3.0]).round(9) + 0.0, bool(error < 1e-12)
        (array([[0., 0., 1.],
               [0., 0., 0.]]), True)

        A closed curve (the last keyframe the first rotation), evaluated beyond its period:

        >>> loop = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1], [1, 0, 0], [0, 0, 0]])
        >>> c = qc.BSpline.interpolate([0, 1, 2, 3, 4], loop, start="periodic", end="periodic",
        ...                            extrapolate="wrap")
        >>> bool(np.allclose(c.angular_acceleration(0.0), c.angular_acceleration(4.0)))
        True
        >>> bool(c(5.0).approx_equal(loop[1]))
        True
        """
        ts, q = as_keyframes(times, rotations, scalar_first)
        order = as_count(order, "order")
        sk, sw = _end(start, "start")
        ek, ew = _end(end, "end")
        opts = _options(form, extrapolate, keep_signs)
        iterations, tol = _iterations(max_iterations), as_real(tolerance, "tolerance", 0.0, strict=True)
        try:
            native, ctrl, knots, iters, err, t0 = _native.bspline_interpolate(
                ts, q, order, sk, sw, ek, ew, iterations, tol, **opts)
        except ConvergenceError as e:
            raise ConvergenceError(f"{e} (max_iterations = {iterations}, tolerance = {tol!r})") from None
        out = _wrap_bspline(native, ctrl, knots, order, {k: v for k, v in opts.items() if k != "keep_signs"}, t0)
        return (out, (iters, err)) if as_flag(return_info, "return_info") else out

    @classmethod
    @_form_not_frame
    def fit(
        cls,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        knots: Optional[ArrayLike] = None,
        num_control: Optional[int] = None,
        weights: Optional[ArrayLike] = None,
        smoothing: Union[float, str] = 0.0,
        angular_velocities: Optional[ArrayLike] = None,
        *,
        order: int = 4,
        gyro_weight: float = 1.0,
        max_iterations: int = 50,
        tolerance: float = 1e-12,
        form: str = "local",
        extrapolate: str = "raise",
        scalar_first: bool = False,
        energy: str = "acceleration",
        inertia: Optional[ArrayLike] = None,
        loss: str = "linear",
        loss_scale: float = 1.0,
        gyro_times: Optional[ArrayLike] = None,
        estimate_gyro_bias: bool = False,
        allow_unconverged: bool = False,
    ) -> Tuple["BSpline", FitReport]:
        """Fit a least-squares B-spline to noisy orientation samples (and optional gyro samples).

        Minimises

        .. math::

            \\sum_s w_s \\lvert \\operatorname{Log}(q(t_s)^{-1} y_s) \\rvert^2
            + g^2 \\sum_s \\lvert \\Omega(t_s) - \\omega_s \\rvert^2
            + \\lambda \\int \\lvert \\dot\\Omega \\rvert^2 \\, dt

        (``g`` = ``gyro_weight``, λ = ``smoothing``; the integral over the whole domain,
        Gauss–Legendre per knot span; λ in s³ with dimensionless weights, as scipy's
        ``make_smoothing_spline``'s ``lam``; across a gap in the samples the curve is the
        minimum-energy bridge) by Levenberg–Marquardt with the analytic Jacobians and banded
        normal equations. Give ``knots`` (``num_control + order`` values) or ``num_control``
        (clamped uniform knots over the sample times).

        Parameters
        ----------
        times : array_like, shape (m,)
            Sample times, finite and strictly increasing. Far-off absolute times are solved
            relative to the first (see :class:`quatcurve.BSpline`).
        rotations : scipy.spatial.transform.Rotation or array_like, shape (m, 4)
            The orientation samples y_s, one per time: a ``Rotation`` or quaternions (scalar-last
            unless ``scalar_first``), finite and non-zero (normalised).
        knots : array_like, optional
            The knots (non-decreasing, ``num_control + order`` values); give this or
            ``num_control``.
        num_control : int, optional
            The number of control rotations, at least ``order``, on clamped uniform knots over
            the sample times; give this or ``knots``.
        weights : array_like, shape (m,), optional
            One dimensionless weight per sample, finite, ``>= 0``, not all zero; default all 1.
        smoothing : float or 'auto', optional
            The weight λ ``>= 0`` of the energy term (default 0: none; units above), or ``'auto'``
            to choose it by generalised cross-validation (see Notes).
        angular_velocities : array_like, shape (m, 3), optional
            Body angular velocity samples ω_s (rad/s), e.g. a gyroscope, at ``times`` (or at
            ``gyro_times``).
        order : int, optional
            The B-spline order (default 4, cubic; ``>= 3`` for ``smoothing='auto'``).
        gyro_weight : float, optional
            The weight g (finite, ``>= 0``, default 1) of the gyro residuals, in s: it scales
            their rad/s to the rad of the orientation residuals.
        max_iterations : int, optional
            The most Levenberg–Marquardt iterations (``>= 1``), default 50.
        tolerance : float, optional
            The convergence tolerance (finite, ``> 0``), default 1e-12.
        form : {'local', 'global'}, optional
            The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
            ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
            reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
            frame of returned rates (``frame=`` here raises ``TypeError``).
        extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
            What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
            the end orientation with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
            curve repeated with its period (see :class:`quatcurve.Curve`).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
        energy : {'acceleration', 'torque'}, optional
            The smoothing term: ``'acceleration'`` (default) ``λ ∫|Ω̇|² dt``; ``'torque'``
            ``λ ∫|τ|² dt`` with ``τ = IΩ̇ + Ω × IΩ`` (λ in rad²/(N²·m²·s)).
        inertia : array_like, optional
            The inertia tensor for ``energy='torque'`` (only then): 3×3 symmetric positive
            definite, or 3 principal moments, kg·m². Local form only.
        loss : {'linear', 'huber', 'cauchy'}, optional
            The robust loss ρ of the orientation terms, as ``scipy.optimize.least_squares``
            defines them: each sample's term becomes ``C² ρ(w_s|r_s|²/C²)`` (``r_s`` its
            3-vector residual; the gyro and smoothing terms stay squares), solved by
            iteratively reweighted Levenberg–Marquardt (weights ρ'). Default ``'linear'``
            (plain least squares).
        loss_scale : float, optional
            The scale C of the loss (rad, ``> 0``), default 1.
        gyro_times : array_like, optional
            The times of ``angular_velocities`` when they are not ``times`` (an IMU at its own
            rate); inside the curve's domain.
        estimate_gyro_bias : bool, optional
            Fit a constant body bias b too, with gyro residuals ``ω_j − b − Ω(u_j)``; reported
            as ``report.gyro_bias``. Needs ``angular_velocities``.
        allow_unconverged : bool, optional
            Return the curve with ``report.converged`` False instead of raising
            :class:`quatcurve.ConvergenceError` when ``max_iterations`` is reached.

        Returns
        -------
        curve : BSpline
            The fitted :class:`quatcurve.BSpline`.
        report : FitReport
            A :class:`quatcurve.FitReport`: iterations, convergence, RMS residuals (rad,
            rad/s), the gyro bias, λ, ``effective_dof`` and ``gcv``.

        Raises
        ------
        ValueError
            If both or neither of ``knots`` and ``num_control`` are given, ``num_control`` is
            less than ``order``, the samples are bad (naming the argument and index), a weight is
            negative or not finite or all are zero, ``smoothing`` is negative or a string other
            than ``'auto'``, ``gyro_weight < 0``, ``tolerance <= 0``, ``max_iterations < 1``,
            ``inertia`` is given without ``energy='torque'`` or missing with it or used with
            ``form='global'`` (naming ``inertia``), ``angular_velocities`` has the wrong
            count, a gyro time is outside the domain, ``estimate_gyro_bias`` has no gyro
            samples, ``smoothing='auto'`` has fewer than 5 samples, or an option is not one of
            its choices.
        ConvergenceError
            If the iteration stops before ``tolerance`` (``max_iterations`` reached) and
            ``allow_unconverged`` is False; its ``.report`` is the :class:`quatcurve.FitReport`
            of where it stopped. (A ``ValueError`` subclass.)
        TypeError
            If ``smoothing`` is neither a number nor a string, a flag is not a bool, a count
            is not an integer, or ``frame=`` is given.

        See Also
        --------
        quatcurve.RigidMotion.fit : The same for poses (positions too).
        quatcurve.BSpline.interpolate : Through keyframes exactly.

        Notes
        -----
        ``smoothing="auto"`` chooses λ by generalised cross-validation, as scipy's
        ``make_smoothing_spline(lam=None)``: it minimises ``GCV(λ) = m·RSS(λ)/(m − tr H(λ))²``
        (``m`` scalar data residuals, 3 per orientation sample of non-zero weight and 3 per gyro
        sample; ``RSS`` their weighted squares; ``H`` the hat matrix of the problem linearised at
        the fit, ``tr H = tr((JᵀWJ + λP)⁻¹JᵀWJ)``, ``J`` the data Jacobian, ``P`` the energy
        term's Gauss–Newton matrix; with a robust ``loss`` ``W`` holds the IRLS weights at the
        fit) over ``log λ`` in ``[1e-8 s, s n⁴]``, ``s = tr(JᵀWJ)/tr(P)`` at the start and ``n``
        the controls (so λ scales with the time unit: times ×c give λ ×c³). Gauss–Newton rounds
        each choose λ on the linearised problem (one banded factorisation and selected inverse
        per trial λ) and take that model's step, until λ settles; a final Levenberg–Marquardt
        solve at that λ polishes. Needs at least 5 samples and ``order >= 3``. The report gives
        ``smoothing`` (λ), ``effective_dof`` (tr H) and ``gcv``, for a given λ as well (one more
        assembly of the normal equations at the result).

        Examples
        --------
        Noise-free samples of a smooth motion are fitted closely by 10 control rotations:

        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> t = np.linspace(0, 2, 400)
        >>> c, rep = qc.BSpline.fit(t, R.from_rotvec(np.c_[np.sin(t), t, 0 * t]), num_control=10)
        >>> rep.converged, bool(rep.rms_orientation < 1e-3)
        (True, True)

        With noise (0.01 rad per axis) and λ chosen by cross-validation, the curve is nearer
        the truth than the samples are:

        >>> rng = np.random.default_rng(0)
        >>> t = np.linspace(0, 4, 200)
        >>> truth = R.from_rotvec(np.c_[np.sin(t), 0.5 * t, 0 * t])
        >>> noisy = truth * R.from_rotvec(rng.normal(scale=0.01, size=(200, 3)))
        >>> c, rep = qc.BSpline.fit(t, noisy, num_control=12, smoothing="auto")
        >>> err = np.sqrt(np.mean((c(t) * truth.inv()).magnitude() ** 2))
        >>> bool(err < 0.5 * rep.rms_orientation), bool(rep.smoothing > 0)
        (True, True)
        """
        ts, q = as_keyframes(times, rotations, scalar_first)
        if (knots is None) == (num_control is None):
            raise ValueError("give exactly one of knots and num_control")
        kn = None if knots is None else as_times(knots, "knots")
        nc = 0 if num_control is None else as_count(num_control, "num_control")
        w = None if weights is None else _weights(weights, len(ts))
        g = None if angular_velocities is None else as_points(angular_velocities, "angular_velocities")
        lam, auto = _smoothing(smoothing)
        opts = _options(form, extrapolate, False)
        o = as_count(order, "order")
        energy = as_choice(energy, "energy", ("acceleration", "torque"))
        if (energy == "torque") != (inertia is not None):
            raise ValueError("inertia is required for energy='torque' and only used with it")
        from .dynamics import _inertia

        gt = None if gyro_times is None else as_times(gyro_times, "gyro_times")
        try:
            native, ctrl, k, stats, t0 = _native.bspline_fit(
                ts, q, o, kn, nc, w, lam, g, as_real(gyro_weight, "gyro_weight", 0.0),
                _iterations(max_iterations), as_real(tolerance, "tolerance", 0.0, strict=True),
                form=opts["form"], extrapolate=opts["extrapolate"], inertia=_inertia(inertia),
                loss=as_choice(loss, "loss", ("linear", "huber", "cauchy")),
                loss_scale=as_real(loss_scale, "loss_scale", 0.0, strict=True), gyro_times=gt,
                estimate_gyro_bias=as_flag(estimate_gyro_bias, "estimate_gyro_bias"),
                allow_unconverged=as_flag(allow_unconverged, "allow_unconverged"), auto_smoothing=auto,
            )
        except ConvergenceError as e:
            if isinstance(getattr(e, "report", None), tuple):
                e.report = _fit_report(e.report)
            raise
        curve = _wrap_bspline(native, ctrl, k, o, {"form": opts["form"], "extrapolate": opts["extrapolate"]}, t0)
        return curve, _fit_report(stats)


    @classmethod
    @_form_not_frame
    def minimum_energy(
        cls,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        energy: str = "acceleration",
        inertia: Optional[ArrayLike] = None,
        start: Any = "natural",
        end: Any = "natural",
        order: int = 4,
        knots_per_interval: int = 4,
        *,
        form: str = "local",
        extrapolate: str = "raise",
        scalar_first: bool = False,
        max_iterations: int = 100,
        tolerance: float = 1e-12,
        return_info: bool = False,
    ) -> Any:
        """The least-energy B-spline through keyframes: least angular acceleration or torque.

        Among B-splines of ``order`` (3..6) through every keyframe (error ≤ ``tolerance`` rad),
        the one of least energy: ``energy="acceleration"``, ``∫|Ω̇|² dt``, or ``"torque"``,
        ``∫|τ|² dt`` with ``τ = I Ω̇ + Ω × I Ω`` for ``inertia`` — the paper's open problem.
        About one axis the acceleration optimum is the natural cubic spline of the angles; with
        an isotropic inertia the torque optimum is the acceleration optimum.

        The space: ``knots_per_interval`` equal knot spans between consecutive keyframes.
        Solved by equality-constrained Gauss–Newton (SQP) on banded KKT systems, O(n) per
        iteration, from :meth:`interpolate`'s curve (made to meet the keyframes and end rates
        first; the result never has more energy than it) and, for the torque on open curves,
        also from the cumulative Hermite spline with the same ends (a local method: the lower
        of the two is returned, ``MinimumEnergyReport.chosen_start``).

        Parameters
        ----------
        times : array_like, shape (n,)
            Keyframe times, finite and strictly increasing, at least 2.
        rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
            The keyframe rotations, one per time: a ``Rotation`` or quaternions (scalar-last unless
            ``scalar_first``), finite and non-zero (normalised).
        energy : {'acceleration', 'torque'}, optional
            The energy minimised (default ``'acceleration'``).
        inertia : array_like, optional
            For ``energy='torque'`` only: 3×3 symmetric positive definite, or 3 principal
            moments (kg·m²).
        start, end : str or array_like or tuple, optional
            End conditions as :meth:`interpolate`'s, except that ``'natural'`` (default)
            imposes nothing (the natural boundary conditions come out of the minimisation); a
            rate ω (or ``('clamped', ω)``) is the body angular velocity (rad/s), ``'periodic'``
            a closed curve.
        order : int, optional
            The order, 3..6 (default 4).
        knots_per_interval : int, optional
            Knot spans between consecutive keyframes, 1..1000 (default 4).
        form : {'local', 'global'}, optional
            The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
            ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
            reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
            frame of returned rates (``frame=`` here raises ``TypeError``).
        extrapolate : {'raise', 'clamp', 'extend', 'wrap'}, optional
            What a time outside the domain gives: ``'raise'`` (default) a ``ValueError``, ``'clamp'``
            the end orientation with zero rates, ``'extend'`` the end spans continued, ``'wrap'`` the
            curve repeated with its period (see :class:`quatcurve.Curve`).
        scalar_first : bool, optional
            Quaternions given are ``(w, x, y, z)``, not the default scalar-last ``(x, y, z, w)``.
        max_iterations : int, optional
            The most SQP iterations (default 100).
        tolerance : float, optional
            The keyframe error to reach (rad, ``> 0``), default 1e-12.
        return_info : bool, optional
            Also return the :class:`quatcurve.MinimumEnergyReport`.

        Returns
        -------
        curve : BSpline
            The least-energy :class:`quatcurve.BSpline`.
        report : MinimumEnergyReport
            Only with ``return_info=True``: the energy reached, the start's, iterations,
            keyframe and rate errors, starts.

        Raises
        ------
        ValueError
            If the keyframes or end conditions are bad (as :meth:`interpolate`), ``energy`` is
            not one of its choices, ``inertia`` is missing for the torque or given for the
            acceleration or not positive definite, ``order`` is outside 3..6,
            ``knots_per_interval`` outside 1..1000, or ``tolerance`` not positive and finite.
        ConvergenceError
            If the keyframes are not met to ``tolerance`` ("did not converge"); its ``.report``
            is the :class:`quatcurve.MinimumEnergyReport` of the attempt that ended with the
            least energy (``iterations``: all starts'). (A ``ValueError`` subclass.)
        TypeError
            If a count is not an integer or ``frame=`` is given.

        See Also
        --------
        quatcurve.BSpline.interpolate : The interpolating curve it starts from.
        quatcurve.dynamics.acceleration_energy : The energy of any curve.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 0, 2.5]])
        >>> c, rep = qc.BSpline.minimum_energy([0, 1, 2.5, 3], keys, return_info=True)
        >>> float(np.abs((c([0, 1, 2.5, 3]) * keys.inv()).magnitude()).max()) < 1e-10
        True
        >>> rep.energy <= qc.dynamics.acceleration_energy(qc.BSpline.interpolate([0, 1, 2.5, 3], keys))
        True

        The least torque for a body with unequal principal moments (kg·m²):

        >>> c, rep = qc.BSpline.minimum_energy([0, 1, 2.5, 3], keys, energy="torque", inertia=[1, 2, 3],
        ...                                    return_info=True)
        >>> rep.starts, bool(rep.energy <= rep.start_energy)
        (2, True)
        """
        from .dynamics import _inertia

        ts, q = as_keyframes(times, rotations, scalar_first)
        if energy not in ("acceleration", "torque"):
            raise ValueError(f"energy must be 'acceleration' or 'torque', got {energy!r}")
        if energy == "torque" and inertia is None:
            raise ValueError("inertia is required for energy='torque'")
        if energy == "acceleration" and inertia is not None:
            raise ValueError("inertia is only used with energy='torque'")
        i = _inertia(inertia) if energy == "torque" else None
        o = as_count(order, "order")
        sk, sw = _end(start, "start")
        ek, ew = _end(end, "end")
        opts = _options(form, extrapolate, False)
        try:
            native, ctrl, knots, stats, t0 = _native.bspline_minimum_energy(
                ts, q, o, sk, sw, ek, ew, as_count(knots_per_interval, "knots_per_interval"), i,
                _iterations(max_iterations), as_real(tolerance, "tolerance", 0.0, strict=True),
                form=opts["form"], extrapolate=opts["extrapolate"],
            )
        except ConvergenceError as e:
            if isinstance(getattr(e, "report", None), tuple):
                e.report = MinimumEnergyReport(*e.report)
            raise
        out = _wrap_bspline(native, ctrl, knots, o, {"form": opts["form"], "extrapolate": opts["extrapolate"]}, t0)
        return (out, MinimumEnergyReport(*stats)) if as_flag(return_info, "return_info") else out


class PiecewiseSlerp(BSpline):
    """Piecewise slerp through keyframes (paper §4.1): the order-2 B-spline, C⁰.

    Through ``rotations[i]`` at strictly increasing ``times[i]``: on ``[t_{i−1}, t_i]``,
    ``q(t) = q_{i−1} exp(ω_i s)``, ``s`` the local fraction, ``ω_i = log(q_{i−1}⁻¹ q_i)``;
    constant angular velocity on each piece, jumps at the keyframes (angular acceleration 0
    inside the pieces).

    It *is* the order-2 :class:`quatcurve.BSpline` (``isinstance(c, BSpline)``,
    ``c.order == 2``) on the knots ``(t_0, t_0, t_1, ..., t_n, t_n)``, built from keyframes
    instead of control rotations and knots. Pickling replays ``PiecewiseSlerp(times, rotations)``.

    Parameters
    ----------
    times : array_like, shape (n,)
        Keyframe times, finite and strictly increasing, at least 2.
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
        The keyframe rotations, one per time: a ``Rotation`` or quaternions (scalar-last unless
        ``scalar_first``), finite and non-zero (normalised).
    form : {'local', 'global'}, optional
        The construction form of the product: ``'local'`` (default), ``q_0 Π exp(ω_i B̃_i)`` with
        ``ω_i = log(q_{i−1}⁻¹ q_i)``; ``'global'``, the mirror ``(Π exp(ω_i B̃_i)) q_0`` (factors in
        reverse order) with ``ω_i = log(q_i q_{i−1}⁻¹)``. Not to be confused with ``frame``, the
        frame of returned rates (``frame=`` here raises ``TypeError``).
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
        If an argument has the wrong type (a flag that is not a bool, a count that is not an
        integer), or ``frame=`` is given (the construction form is ``form=``).

    See Also
    --------
    quatcurve.HermiteSpline : C¹ through the same keyframes.
    quatcurve.BSpline.interpolate : C² through the same keyframes.

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.PiecewiseSlerp([0, 1, 3], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 0]]))
    >>> c(0.5).as_rotvec().round(12)
    array([0. , 0. , 0.5])
    >>> c.angular_velocity(2.0).round(12)   # back by 1 rad in 2 s
    array([ 0. ,  0. , -0.5])
    >>> c.order, isinstance(c, qc.BSpline)
    (2, True)
    """

    @_form_not_frame
    def __init__(
        self,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        *,
        form: str = "local",
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        ts, q = as_keyframes(times, rotations, scalar_first)
        opts = _options(form, extrapolate, keep_signs)
        native = _native.piecewise_slerp(ts, q, **opts)
        self.order = 2
        Curve.__init__(self, native, (ts, q), opts)

    @property
    def controls(self) -> Rotation:
        """The keyframe rotations, the order-2 B-spline's controls.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> c = qc.PiecewiseSlerp([0, 1, 3], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1]]))
        >>> c.controls.as_rotvec().round(12).tolist()
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 1.0]]
        """
        return _used_signs(self._args[1], self._kwargs)

    @property
    def knots(self) -> np.ndarray:
        """The keyframe times with the first and last repeated, the order-2 B-spline's knots.

        Examples
        --------
        >>> import quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> c = qc.PiecewiseSlerp([0, 1, 3], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1]]))
        >>> c.knots.tolist()                      # BSpline(c.controls, 2, c.knots, keep_signs=True) is c
        [0.0, 0.0, 1.0, 3.0, 3.0]
        """
        ts = self._args[0]
        return np.concatenate([ts[:1], ts, ts[-1:]])
