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

    ``q(t) = q_0 Π exp(ω_i β̃_{i,n}(u))``, ``u = (t − t0)/(t1 − t0)``, ``ω_i = log(q_{i−1}⁻¹ q_i)``;
    starts at ``rotations[0]`` and ends at ``rotations[-1]``.

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 0.4], [0, 0, 0.9], [0, 0, 1.2]])
    >>> c = qc.Bezier(keys, times=(0.0, 2.0))
    >>> round(float(c(1.0).as_rotvec()[2]), 6)   # (0 + 3·0.4 + 3·0.9 + 1.2)/8
    0.6375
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
    """Cubic Hermite quaternion curve (paper §5.2): ``rot_a`` at ``times[0]`` to ``rot_b`` at
    ``times[1]`` with physical body angular velocities ``omega_a``, ``omega_b`` (rad/s) at the
    ends and ``revolutions`` extra whole turns.

    It *is* a cubic :class:`Bezier` (``isinstance(c, Bezier)``), built from end conditions instead
    of control rotations: with ``h = t1 − t0`` and S³ end rates ``ω_a = Ω_a h/2``, ``ω_b = Ω_b h/2``
    the increments are ``ω_1 = ω_a/3``, ``ω_3 = ω_b/3``, ``ω_2 = log(exp(ω_1)⁻¹ q_a⁻¹ q_b
    exp(ω_3)⁻¹)`` plus ``n π`` along its axis for ``revolutions = n``. Pickling replays
    ``Hermite(...)``.

    ``extrapolate``, for a time outside ``domain``: ``"raise"`` (default), ``"clamp"``,
    ``"extend"`` or ``"wrap"`` (what each gives: :class:`quatcurve.Curve`).

    >>> import numpy as np, quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> c = qc.Hermite(R.identity(), R.from_rotvec([0, 1, 0]), [0, 0, 20], [5, 0, 0], revolutions=2)
    >>> c.angular_velocity([0.0, 1.0]).round(9)
    array([[ 0.,  0., 20.],
           [ 5.,  0.,  0.]])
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
