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

#: Raised when an iterative solver stops before its tolerance (a ``ValueError``); from
#: :meth:`BSpline.fit` it carries ``.report``, the :class:`FitReport` of where it stopped, and
#: from :meth:`BSpline.minimum_energy` its :class:`MinimumEnergyReport`.
ConvergenceError = _native.ConvergenceError

ArrayLike = Any


class FitReport(NamedTuple):
    """What :meth:`BSpline.fit` did: ``iterations`` (Levenberg–Marquardt steps, and with
    ``smoothing="auto"`` the Gauss–Newton rounds that chose λ), ``converged``, final ``cost``
    (the robust one with a ``loss``), ``rms_orientation`` (rad, weighted, plain squares),
    ``rms_angular_velocity`` (rad/s, after the bias; 0 without gyro samples), ``gyro_bias``
    (rad/s, body frame, shape (3,); zeros unless ``estimate_gyro_bias``), ``smoothing`` (the λ
    used: given or chosen; s³ for the acceleration energy), ``effective_dof`` (tr H, the trace of
    the hat matrix linearised at the result; the number of scalar unknowns at λ = 0) and ``gcv``
    (the generalised cross-validation score ``m·RSS/(m − tr H)²`` there; ``inf`` when
    ``m <= tr H``)."""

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
    """What :meth:`BSpline.minimum_energy` did: the ``energy`` reached (the Gauss–Legendre sum
    minimised: rad²/s³, or (N·m)²·s for the torque), the ``start_energy`` (interpolation's curve),
    SQP ``iterations`` (all starts), the largest ``keyframe_error`` (rad) and clamped-end
    ``rate_error`` (rad/s), the number of ``starts`` solved from (2 for the torque on open curves:
    interpolation's curve and the cumulative Hermite spline with the same ends) and the
    ``chosen_start`` returned (0 interpolation's, 1 Hermite's: the lower energy)."""

    energy: float
    start_energy: float
    iterations: int
    keyframe_error: float
    rate_error: float
    starts: int
    chosen_start: int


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


def _wrap_bspline(native: Any, controls: np.ndarray, knots: np.ndarray, order: int, opts: dict, t0: float = 0.0) -> "BSpline":
    """A :class:`BSpline` around a solved native curve (``knots`` measured from ``t0``); pickling
    replays ``BSpline(controls, order, knots, t0=t0, keep_signs=True)``."""
    obj = BSpline.__new__(BSpline)
    obj.order = order
    origin = {"t0": float(t0)} if t0 != 0.0 else {}
    Curve.__init__(obj, native, (controls,), {"order": order, "knots": knots, **origin, **opts, "keep_signs": True})
    return obj


class BSpline(Curve):
    """B-spline quaternion curve of ``order`` k (degree k − 1), paper §5.3 and appendix.

    ``knots=None`` (default): uniform knots, control rotation ``i`` at ``t0 + i·dt``, phantom
    end rotations so the curve starts at ``rotations[0]`` and ends at ``rotations[-1]``; domain
    ``[t0, t0 + n·dt]``. With ``knots`` (``len(rotations) + order`` non-decreasing values, measured
    from the time ``t0``, default 0) the domain is ``t0 + [knots[order − 1], knots[n + 1]]``.
    C^{k−2}; moving one control rotation changes the curve only on k knot spans.

    Far-off absolute times (Unix seconds, about 1.4·10⁹ s, where doubles are 0.24 µs apart) lose
    nothing: ``interpolate``, ``fit`` and ``minimum_energy`` solve on the times relative to the first
    one and keep it as the curve's ``t0``, so the curve is the one built on relative times (to the bit), evaluated
    at the same instants (``t − t0`` is exact for times within a factor of two of ``t0``).

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0.2 * i, 0, 0.1] for i in range(5)])
    >>> qc.BSpline(keys, dt=0.5).domain
    (0.0, 2.0)
    >>> c = qc.BSpline(keys, order=4, knots=[0, 0, 0, 0, 0.7, 2, 2, 2, 2])
    >>> bool(abs((c(2.0) * keys[4].inv()).magnitude()) < 1e-12)
    True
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
        """The B-spline of ``order`` (3..6) through ``rotations[j]`` at ``times[j]`` (C^{order−2}).

        Knots: ``order``-fold at the ends, interior knots at the keyframe times (even order) or their
        midpoints (odd order); periodic curves continue the times by the period. End conditions
        ``start``/``end``: ``"natural"`` (zero angular acceleration; orders 5–6 also zero jerk),
        a body angular velocity ω (rad/s) or ``("clamped", ω)`` (orders 5–6 also Ω̇ = 0), or
        ``"periodic"`` for both (first and last keyframes the same rotation; even orders). Solved by
        Newton's method on the keyframe residuals with the analytic Jacobians (O(n) per iteration);
        keyframe error ≤ ``tolerance`` rad or ``ValueError`` ("did not converge"). Keyframes take
        the short way between neighbours unless ``keep_signs``. ``return_info=True`` returns
        ``(curve, (iterations, max_keyframe_error))``.

        ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
        ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 0, 2.5]])
        >>> c = qc.BSpline.interpolate([0, 1, 2.5, 3], keys)
        >>> float(np.abs((c([0, 1, 2.5, 3]) * keys.inv()).magnitude()).max()) < 1e-12
        True
        >>> float(np.abs(c.angular_acceleration([0.0, 3.0])).max()) < 1e-9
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
        except ValueError as e:
            if "did not converge" not in str(e):
                raise
            raise ValueError(f"{e} (max_iterations = {iterations}, tolerance = {tol!r})") from None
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
        """Least-squares B-spline through noisy orientation samples (and optional body angular
        velocity samples ``angular_velocities`` (n, 3), rad/s, e.g. a gyroscope, at the same times).

        Minimises ``Σ w_s |Log(q(t_s)⁻¹ y_s)|² + gyro_weight² Σ |Ω(t_s) − ω_s|² + smoothing ∫|Ω̇|² dt``
        (the integral over the whole domain, Gauss–Legendre per knot span; ``smoothing`` in s³ with
        dimensionless weights, as scipy's ``make_smoothing_spline``'s ``lam``; across a gap the curve
        is the minimum-energy bridge) by Levenberg–Marquardt with the analytic Jacobians and banded
        normal equations. Give ``knots`` (``num_control + order`` values) or
        ``num_control`` (clamped uniform knots over the sample times). ``weights``: one per sample,
        finite, ``>= 0``, not all zero; ``smoothing`` finite ``>= 0`` or ``"auto"`` (another
        string: ``ValueError``; another type: ``TypeError``); ``gyro_weight`` finite ``>= 0``;
        ``tolerance`` finite ``> 0``; ``max_iterations >= 1`` (``ValueError`` naming the argument and
        index otherwise). Returns ``(curve, report)``.

        ``smoothing="auto"`` chooses λ by generalised cross-validation, as scipy's
        ``make_smoothing_spline(lam=None)``: it minimises ``GCV(λ) = m·RSS(λ)/(m − tr H(λ))²``
        (``m`` scalar data residuals, 3 per orientation sample of non-zero weight and 3 per gyro
        sample; ``RSS`` their weighted squares; ``H`` the hat matrix of the problem linearised at
        the fit, ``tr H = tr((JᵀWJ + λP)⁻¹JᵀWJ)``, ``J`` the data Jacobian, ``P`` the energy
        term's Gauss–Newton matrix; with a robust ``loss`` ``W`` holds the IRLS weights at the
        fit) over ``log λ`` in ``[1e-8 s, s n⁴]``, ``s = tr(JᵀWJ)/tr(P)`` at the start and ``n``
        the controls (so λ scales with the time unit: times ×c give λ ×c³). Gauss–Newton rounds each choose λ
        on the linearised problem (one banded factorisation and selected inverse per trial λ) and
        take that model's step, until λ settles; a final Levenberg–Marquardt solve at that λ
        polishes. Needs at least 5 samples and ``order >= 3``. The report gives ``smoothing``
        (λ), ``effective_dof`` (tr H) and ``gcv``, for a given λ as well (one more assembly of the
        normal equations at the result).

        ``energy="torque"`` with ``inertia`` (3×3 or 3 principal moments, kg·m²; local form only:
        ``form="global"`` raises ``ValueError`` naming ``inertia``) makes the smoothing term
        ``smoothing ∫|τ|² dt``, ``τ = IΩ̇ + Ω × IΩ``, λ in rad²/(N²·m²·s).

        ``loss`` ``"linear"`` (default), ``"huber"`` or ``"cauchy"`` with ``loss_scale`` C
        (radians), as ``scipy.optimize.least_squares`` defines them: each sample's orientation
        term becomes ``C² ρ(w_s|r_s|²/C²)`` (``r_s`` its 3-vector residual; the gyro and smoothing
        terms stay squares), solved by iteratively reweighted Levenberg–Marquardt (weights ρ').

        ``gyro_times``: the times of ``angular_velocities`` when they are not ``times`` (an IMU at
        its own rate; inside the curve's domain). ``estimate_gyro_bias=True`` fits a constant body
        bias b with the gyro residuals ``ω_j − b − Ω(u_j)``, reported as ``report.gyro_bias``.

        When the iteration stops before ``tolerance`` (``max_iterations`` reached), raises
        :class:`quatcurve.ConvergenceError` (a ``ValueError``) with ``.report``, unless
        ``allow_unconverged=True``, which returns the curve with ``report.converged`` False.

        ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
        ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> t = np.linspace(0, 2, 400)
        >>> c, rep = qc.BSpline.fit(t, R.from_rotvec(np.c_[np.sin(t), t, 0 * t]), num_control=10)
        >>> rep.converged, rep.rms_orientation < 1e-3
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
        """The B-spline of ``order`` (3..6) through every keyframe (error ≤ ``tolerance`` rad)
        of least energy: ``energy="acceleration"``, ``∫|Ω̇|² dt``, or ``"torque"``, ``∫|τ|² dt``
        with ``τ = I Ω̇ + Ω × I Ω`` for ``inertia`` (3×3 symmetric positive definite, or 3
        principal moments; kg·m²) — the paper's open problem.

        The space: ``knots_per_interval`` equal knot spans between consecutive keyframes. Ends as
        :meth:`interpolate`'s, but ``"natural"`` imposes nothing (the natural boundary conditions
        come out of the minimisation), a rate ω (or ``("clamped", ω)``) the body angular velocity
        (rad/s), ``"periodic"`` a closed curve. About one axis the acceleration optimum is the
        natural cubic spline of the angles; with an isotropic inertia the torque optimum is the
        acceleration optimum. Solved by equality-constrained Gauss–Newton (SQP) on banded KKT
        systems, O(n) per iteration, from :meth:`interpolate`'s curve (made to meet the keyframes
        and end rates first; the result never has more energy than it) and, for the torque on open
        curves, also from the cumulative Hermite spline with the same ends (a local method: the
        lower of the two is returned, ``MinimumEnergyReport.chosen_start``); raises
        :class:`quatcurve.ConvergenceError` (a ``ValueError``, "did not converge") when it does
        not reach the tolerance, with ``.report`` the :class:`MinimumEnergyReport` of the attempt
        that ended with the least energy (``iterations``: all starts'). ``return_info=True`` returns
        ``(curve, MinimumEnergyReport)``.

        >>> import numpy as np, quatcurve as qc
        >>> from scipy.spatial.transform import Rotation as R
        >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 0, 2.5]])
        >>> c, rep = qc.BSpline.minimum_energy([0, 1, 2.5, 3], keys, return_info=True)
        >>> float(np.abs((c([0, 1, 2.5, 3]) * keys.inv()).magnitude()).max()) < 1e-10
        True
        >>> rep.energy <= qc.dynamics.acceleration_energy(qc.BSpline.interpolate([0, 1, 2.5, 3], keys))
        True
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
                as_count(max_iterations, "max_iterations"), float(tolerance), form=opts["form"], extrapolate=opts["extrapolate"],
            )
        except ConvergenceError as e:
            if isinstance(getattr(e, "report", None), tuple):
                e.report = MinimumEnergyReport(*e.report)
            raise
        out = _wrap_bspline(native, ctrl, knots, o, {"form": opts["form"], "extrapolate": opts["extrapolate"]}, t0)
        return (out, MinimumEnergyReport(*stats)) if return_info else out


class PiecewiseSlerp(BSpline):
    """Piecewise slerp through ``rotations[i]`` at strictly increasing ``times[i]`` (paper §4.1):
    on ``[t_{i−1}, t_i]``, ``q(t) = q_{i−1} exp(ω_i s)``, s the local fraction.

    It *is* the order-2 :class:`BSpline` (``isinstance(c, BSpline)``, ``c.order == 2``) on the knots
    ``(t_0, t_0, t_1, ..., t_n, t_n)``, built from keyframes instead of control rotations and knots.
    Pickling replays ``PiecewiseSlerp(times, rotations)``.

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.PiecewiseSlerp([0, 1, 3], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 0]]))
    >>> c.angular_velocity(2.0).round(12)
    array([ 0. ,  0. , -0.5])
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
