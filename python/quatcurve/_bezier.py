"""Bézier and Hermite quaternion curves (paper eq. 10 and §5.2) over one time interval."""

from __future__ import annotations

from typing import Any, Sequence, Union

from scipy.spatial.transform import Rotation

from . import _native
from ._convert import as_int, as_interval, as_quat1, as_quats, as_vec3
from ._curve import Curve, _form_not_frame, _options

__all__ = ["Bezier", "Hermite"]

ArrayLike = Any


class Bezier(Curve):
    """Cumulative Bézier quaternion curve of degree ``n = len(rotations) − 1`` (paper eq. 10).

    .. math::

        q(t) = q_0 \\prod_{i=1}^{n} \\exp\\bigl(\\omega_i \\tilde\\beta_{i,n}(u)\\bigr), \\quad
        u = \\frac{t - t_0}{t_1 - t_0}, \\quad \\omega_i = \\log(q_{i-1}^{-1} q_i)

    with ``β̃_{i,n}(u) = Σ_{j≥i} β_{j,n}(u)`` the cumulative Bernstein basis. The curve starts
    at ``rotations[0]`` and ends at ``rotations[-1]``; about one fixed axis it is the scalar
    Bézier curve of the angles. Derivatives (Ω, Ω̇, Ω̈) are exact, from the Rust core.

    Parameters
    ----------
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n + 1, 4)
        The n + 1 control rotations, at least 2: a ``Rotation`` or quaternions (scalar-last unless
        ``scalar_first``), finite and non-zero (normalised).
    times : (float, float), optional
        The time interval ``(t0, t1)``, ``t0 < t1``, that ``u ∈ [0, 1]`` maps onto; default
        ``(0, 1)``. Rates are per unit of these times.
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
    quatcurve.Hermite : The cubic Bézier curve given by its end rotations and rates.
    quatcurve.baselines.SlerpBezier : Shoemake's de Casteljau Bézier with slerp.

    Examples
    --------
    About one axis the curve is the scalar Bézier curve of the angles:

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 0.4], [0, 0, 0.9], [0, 0, 1.2]])
    >>> c = qc.Bezier(keys, times=(0.0, 2.0))
    >>> round(float(c(1.0).as_rotvec()[2]), 6)   # (0 + 3·0.4 + 3·0.9 + 1.2)/8
    0.6375

    and its rate at the start is ``n (θ_1 − θ_0)/(t1 − t0) = 3 · 0.4 / 2`` rad/s:

    >>> c.angular_velocity(0.0).round(12)
    array([0. , 0. , 0.6])
    """

    @_form_not_frame
    def __init__(
        self,
        rotations: Union[Rotation, ArrayLike],
        times: Sequence[float] = (0.0, 1.0),
        *,
        form: str = "local",
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        q = as_quats(rotations, "rotations", scalar_first)
        t0, t1 = as_interval(times, "times")
        opts = _options(form, extrapolate, keep_signs)
        native = _native.bezier(q, t0, t1, **opts)
        super().__init__(native, (q,), {"times": (t0, t1), **opts})


class Hermite(Bezier):
    """Cubic Hermite quaternion curve (paper §5.2) between two rotations with given end rates.

    From ``rot_a`` at ``times[0]`` to ``rot_b`` at ``times[1]`` with physical body angular
    velocities ``omega_a``, ``omega_b`` (rad/s) at the ends and ``revolutions`` extra whole turns.

    It *is* a cubic :class:`quatcurve.Bezier` (``isinstance(c, Bezier)``), built from end
    conditions instead of control rotations: with ``h = t1 − t0`` and S³ end rates
    ``ω_a = Ω_a h/2``, ``ω_b = Ω_b h/2`` the increments are ``ω_1 = ω_a/3``, ``ω_3 = ω_b/3``,
    ``ω_2 = log(exp(ω_1)⁻¹ q_a⁻¹ q_b exp(ω_3)⁻¹)`` plus ``n π`` along its axis for
    ``revolutions = n``. Pickling replays ``Hermite(...)``.

    Parameters
    ----------
    rot_a, rot_b : scipy.spatial.transform.Rotation or array_like, shape (4,)
        The start and end orientations: single rotations or quaternions (scalar-last unless
        ``scalar_first``), finite and non-zero.
    omega_a, omega_b : array_like, shape (3,), optional
        The body angular velocities Ω (rad/s, per unit of ``times``) at the start and the end;
        default zero.
    times : (float, float), optional
        The time interval ``(t0, t1)``, ``t0 < t1``; default ``(0, 1)``.
    revolutions : int, optional
        Extra whole turns of the middle increment (each one adds ``π`` to the S³ log, a full
        turn of 2π in SO(3)); negative turns the other way. Default 0.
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
        If ``rot_a`` or ``rot_b`` is not a single rotation, not finite or zero; if ``omega_a``
        or ``omega_b`` is not a finite 3-vector (naming the component); if ``times`` is not
        two increasing finite times; if ``revolutions`` is beyond ``±(2³¹ − 1)``; or an
        option is not one of its choices.
    TypeError
        If ``revolutions`` is not an integer, a flag is not a bool, or ``frame=`` is given.

    See Also
    --------
    quatcurve.HermiteSpline : Piecewise Hermite through many keyframes.
    quatcurve.RigidMotion.hermite : The same with a position half.

    Examples
    --------
    Leave the identity spinning at 20 rad/s about z, arrive at a 1 rad turn about y spinning
    at 5 rad/s about x, two extra turns on the way:

    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.Hermite(R.identity(), R.from_rotvec([0, 1, 0]), [0, 0, 20], [5, 0, 0], revolutions=2)
    >>> c.angular_velocity([0.0, 1.0]).round(9)
    array([[ 0.,  0., 20.],
           [ 5.,  0.,  0.]])
    >>> c(1.0).as_rotvec().round(9) + 0.0
    array([0., 1., 0.])
    >>> isinstance(c, qc.Bezier)
    True
    """

    @_form_not_frame
    def __init__(
        self,
        rot_a: Union[Rotation, ArrayLike],
        rot_b: Union[Rotation, ArrayLike],
        omega_a: ArrayLike = (0.0, 0.0, 0.0),
        omega_b: ArrayLike = (0.0, 0.0, 0.0),
        times: Sequence[float] = (0.0, 1.0),
        revolutions: int = 0,
        *,
        form: str = "local",
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        qa = as_quat1(rot_a, "rot_a", scalar_first)
        qb = as_quat1(rot_b, "rot_b", scalar_first)
        wa = as_vec3(omega_a, "omega_a")
        wb = as_vec3(omega_b, "omega_b")
        t0, t1 = as_interval(times, "times")
        revolutions = as_int(revolutions, "revolutions")
        if abs(revolutions) > 2**31 - 1:
            raise ValueError(f"revolutions = {revolutions} is too large")
        opts = _options(form, extrapolate, keep_signs)
        native = _native.hermite(qa, qb, wa, wb, t0, t1, revolutions, **opts)
        Curve.__init__(self, native, (qa, qb, wa, wb), {"times": (t0, t1), "revolutions": revolutions, **opts})
