"""Piecewise cubic Hermite quaternion splines through keyframes with angular velocities (C¹)."""

from __future__ import annotations

from typing import Any, Optional, Union

from scipy.spatial.transform import Rotation

from . import _native
from ._convert import as_keyframes, as_points
from ._curve import Curve, _form_not_frame, _options

__all__ = ["HermiteSpline"]

ArrayLike = Any


class HermiteSpline(Curve):
    """Piecewise cubic Hermite quaternion curve through keyframes with angular velocities (C¹).

    Through ``rotations[i]`` at ``times[i]`` with body angular velocity
    ``angular_velocities[i]`` (rad/s) at every keyframe; each piece is a cumulative
    :class:`quatcurve.Hermite` curve. By default the rates are the Catmull-Rom-like estimate

    .. math::

        \\Omega_i = \\frac{h_i v_i + h_{i-1} v_{i+1}}{h_{i-1} + h_i}

    with ``v_i = Log(q_{i−1}⁻¹ q_i)/h_{i−1}`` the chord rates and ``h_i = t_{i+1} − t_i``;
    at the ends, their chord rate. The curve is local: moving one keyframe changes it on the
    two pieces next to it only (and, with the default rates, on their neighbours).

    Parameters
    ----------
    times : array_like, shape (n,)
        Keyframe times, finite and strictly increasing, at least 2.
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
        The keyframe rotations, one per time: a ``Rotation`` or quaternions (scalar-last unless
        ``scalar_first``), finite and non-zero (normalised).
    angular_velocities : array_like, shape (n, 3), optional
        The body angular velocity Ω (rad/s, per unit of ``times``) at every keyframe; ``None``
        (default): the estimate above.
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
    quatcurve.BSpline.interpolate : C² (and smoother) interpolation, not local.
    quatcurve.PiecewiseSlerp : C⁰ interpolation.

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 3]])
    >>> c = qc.HermiteSpline([0, 1, 2], keys)
    >>> c.angular_velocity([0.0, 1.0, 2.0]).round(12)   # ends: chord rates 1, 2; middle: their mean
    array([[0. , 0. , 1. ],
           [0. , 0. , 1.5],
           [0. , 0. , 2. ]])

    Given rates are met exactly:

    >>> c = qc.HermiteSpline([0, 1, 2], keys, [[0, 0, 1], [0, 0, 0], [0, 0, -1]])
    >>> c.angular_velocity(1.0).round(12) + 0.0
    array([0., 0., 0.])
    """

    @_form_not_frame
    def __init__(
        self,
        times: ArrayLike,
        rotations: Union[Rotation, ArrayLike],
        angular_velocities: Optional[ArrayLike] = None,
        *,
        form: str = "local",
        extrapolate: str = "raise",
        scalar_first: bool = False,
        keep_signs: bool = False,
    ) -> None:
        ts, q = as_keyframes(times, rotations, scalar_first)
        w = None if angular_velocities is None else as_points(angular_velocities, "angular_velocities")
        opts = _options(form, extrapolate, keep_signs)
        native = _native.hermite_spline(ts, q, w, **opts)
        super().__init__(native, (ts, q, w), opts)
