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
    """Piecewise cubic Hermite quaternion curve through ``rotations[i]`` at ``times[i]``, C¹,
    with body angular velocity ``angular_velocities[i]`` (rad/s) at every keyframe — by default
    the Catmull-Rom-like estimate ``Ω_i = (h_i v_i + h_{i−1} v_{i+1})/(h_{i−1} + h_i)``
    (``v_i = Log(q_{i−1}⁻¹ q_i)/h_{i−1}`` the chord rates; ends: their chord rate).

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.HermiteSpline([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 3]]))
    >>> c.angular_velocity(1.0).round(12)
    array([0. , 0. , 1.5])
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
