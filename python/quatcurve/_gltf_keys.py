"""Keys of glTF animation channels that follow a curve to a tolerance.

The spec's curve of the keys is the one a reader draws, evaluated by the core's sampler
(:class:`quatcurve.AnimationClip`, glTF 2.0 Appendix C); between keys ``t_k < t_c < t_{k+1}``,
``t_d = t_{k+1} - t_k``, ``s = (t_c - t_k) / t_d``:

- ``LINEAR`` translation: ``(1 - s) v_k + s v_{k+1}``.
- ``LINEAR`` rotation (slerp): ``a = arccos |v_k·v_{k+1}|``, ``σ = sign(v_k·v_{k+1})``,
  ``sin(a(1 - s))/sin(a) v_k + σ sin(a s)/sin(a) v_{k+1}``: the spec folds the sign of the dot
  product in, so its slerp always takes the short way; implementations "MAY approximate" (nlerp
  without the sign test is common), which is why keys are also written sign-continuous.
- ``CUBICSPLINE``: ``(2s³ - 3s² + 1) v_k + t_d (s³ - 2s² + s) b_k + (-2s³ + 3s²) v_{k+1}
  + t_d (s³ - s²) a_{k+1}`` with ``b_k`` the out-tangent of key k and ``a_{k+1}`` the in-tangent
  of key k + 1, both per unit time (so ``b_k = dq/dt``); rotations are normalised after. It is
  component-wise, with no sign logic, so consecutive keys must lie in one hemisphere
  (``v_k·v_{k+1} ≥ 0``; the spec asks exporters to avoid ``v_{k+1} = -v_k``). The first
  in-tangent and the last out-tangent are unused and written as zeros (the spec's SHOULD).

:func:`place_keys` starts from given key times and bisects every interval on which the spec's
curve strays from ours by more than the tolerance (checked at ``CHECKS`` points per interval
against ``tolerance / SAFETY``, then confirmed at ``FINAL_CHECKS`` points against
``tolerance``). Whether an interval is split depends only on its two end keys, so splitting
all failing intervals per round gives the same keys as splitting the worst one at a time.
Corners of the curve (times where its derivative jumps) get keys of their own whose in- and
out-tangents are the one-sided derivatives.
Keys sit at float32 times with float32 values, as the file stores them, and the errors are
measured on those stored numbers. Angles are rotation angles (rad) between the spec's
rotation and ours; translation errors are distances.
"""

from __future__ import annotations

from typing import Callable, Dict, NamedTuple, Optional, Sequence, Tuple

import numpy as np

__all__ = ["rotation_angle", "place_keys", "Keys", "quat_rate", "ends_agree"]

#: Interior check points per interval while refining, and the margin below the tolerance they
#: must meet (sampling a smooth error bump at 16 points underestimates its peak by far less).
CHECKS = 16
SAFETY = 1.25
#: Interior points per interval of the confirming check (the reported worst error).
FINAL_CHECKS = 64
#: Curve ends closer than this (rad; times the position scale for translations) are one pose:
#: the channel is a loop and its last key is written equal to its first (below float32's
#: resolution of unit quaternions, ≈ 6e-8, so no stored number moves by more than rounding).
LOOP_TOLERANCE = 1e-7
#: One-sided tangents at a corner t are the derivatives at t ∓ CORNER_STEP·max(1, |t|).
CORNER_STEP = 1e-9

Evaluate = Callable[[np.ndarray, bool], Dict[str, Tuple[np.ndarray, Optional[np.ndarray]]]]


def quat_rate(q: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """``dq/dt = ½ q ⊗ (Ω, 0)`` for scalar-last unit quaternions ``q`` (n, 4) and body angular
    velocities ``Ω`` (n, 3) in rad/s.

    >>> quat_rate(np.array([[0.0, 0, 0, 1]]), np.array([[0.0, 0, 2]])) + 0.0  # 2 rad/s about z
    array([[0., 0., 1., 0.]])
    """
    v, w = q[:, :3], q[:, 3:]
    return 0.5 * np.hstack([w * omega + np.cross(v, omega), -np.einsum("ij,ij->i", v, omega)[:, None]])


def rotation_angle(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Angle (rad) of the rotation between quaternions ``p`` (any norm > 0) and unit ``q``
    (n, 4), either sign: ``2 atan2(|vec(p̄ q)|, |p·q|)``.

    >>> round(float(rotation_angle(np.array([[0.0, 0, 0, 2]]), np.array([[0.0, 0, -np.sin(0.1), -np.cos(0.1)]]))[0]), 12)
    0.2
    """
    p = p / np.linalg.norm(p, axis=1, keepdims=True)
    pv, pw, qv, qw = p[:, :3], p[:, 3:], q[:, :3], q[:, 3:]
    vec = pw * qv - qw * pv - np.cross(pv, qv)
    return 2.0 * np.arctan2(np.linalg.norm(vec, axis=1), np.abs(np.einsum("ij,ij->i", p, q)))


class Keys(NamedTuple):
    """Keys of one or more channels over shared times: ``times`` (n,) (float32 values as float64,
    file time), ``values[kind]`` (n, w) and, for ``CUBICSPLINE``, ``tangents[kind]`` (n, 2, w),
    the in- and out-tangent (dq/dt, dp/dt from the left and from the right: they differ only at
    corners; rotation keys sign-continuous, tangents with their key's sign) and
    ``max_error[kind]`` (rad or distance, the confirming check's worst)."""

    times: np.ndarray
    values: Dict[str, np.ndarray]
    tangents: Optional[Dict[str, np.ndarray]]
    max_error: Dict[str, float]

    def output(self, kind: str) -> np.ndarray:
        """The sampler output as the file stores it: (n, w) values, or for ``CUBICSPLINE``
        (n, 3, w) rows ``[in-tangent, value, out-tangent]`` with the first in-tangent and the
        last out-tangent zero."""
        v = self.values[kind]
        if self.tangents is None:
            return v
        d = self.tangents[kind]
        a, b = d[:, 0].copy(), d[:, 1].copy()
        a[0] = 0.0
        b[-1] = 0.0
        return np.stack([a, v, b], axis=1)


def _f32(a: np.ndarray) -> np.ndarray:
    return a.astype(np.float32).astype(np.float64)


class _Channels:
    """The keys being refined: sorted float32 times, their curve values and in/out tangents
    (float32, the curve's own sign), the loop snaps."""

    def __init__(self, evaluate: Evaluate, kinds: Sequence[str], domain: Tuple[float, float], shift: float,
                 cubic: bool, loops: Dict[str, bool]) -> None:
        self.evaluate, self.kinds, self.domain, self.shift, self.cubic = evaluate, list(kinds), domain, shift, cubic
        self.loops = loops
        self.times = np.zeros(0)
        self.values: Dict[str, np.ndarray] = {k: np.zeros((0, 4 if k == "rotation" else 3)) for k in kinds}
        self.tangents: Dict[str, np.ndarray] = {k: np.zeros((0, 2, v.shape[1])) for k, v in self.values.items()}

    def curve_time(self, tau: np.ndarray) -> np.ndarray:
        return np.clip(tau + self.shift, *self.domain)

    def add(self, tau: np.ndarray, corners: Optional[np.ndarray] = None) -> None:
        """Evaluates keys at file times ``tau`` (float32 values) and merges them in. ``corners``
        (same length, NaN for none): the curve time of a corner (a jump of the derivative) the
        key stands for; its in-tangent is then taken just before the corner, its out-tangent
        just after (``CORNER_STEP`` relative to the time, far from any other break point)."""
        u = self.curve_time(tau)
        got = self.evaluate(u, self.cubic)
        times = np.concatenate([self.times, tau])
        order = np.argsort(times, kind="stable")
        self.times = times[order]
        if self.cubic:
            d_in = {k: got[k][1] for k in self.kinds}
            d_out = dict(d_in)
            at = np.zeros(len(tau), dtype=bool) if corners is None else np.isfinite(corners)
            if at.any():
                c = corners[at]
                step = CORNER_STEP * np.maximum(1.0, np.abs(c))
                left = self.evaluate(np.clip(np.minimum(u[at], c) - step, *self.domain), True)
                right = self.evaluate(np.clip(np.maximum(u[at], c) + step, *self.domain), True)
                for k in self.kinds:
                    d_in[k], d_out[k] = d_in[k].copy(), d_out[k].copy()
                    d_in[k][at], d_out[k][at] = left[k][1], right[k][1]
        for k in self.kinds:
            v = got[k][0]
            n = np.linalg.norm(v, axis=1, keepdims=True) if k == "rotation" else 1.0
            self.values[k] = np.concatenate([self.values[k], _f32(v / n)])[order]
            if self.cubic:
                d = np.stack([d_in[k] / n, d_out[k] / n], axis=1)
                self.tangents[k] = np.concatenate([self.tangents[k], _f32(d)])[order]
        self._snap_loops()

    def _snap_loops(self) -> None:
        for k in self.kinds:
            if self.loops.get(k):
                first, last = self.values[k][0], self.values[k][-1]
                sign = -1.0 if k == "rotation" and float(first @ last) < 0 else 1.0
                self.values[k][-1] = sign * first

    def errors(self, intervals: np.ndarray, m: int) -> Dict[str, np.ndarray]:
        """Worst error of each interval ``i`` (between keys i and i + 1) at ``m`` interior points."""
        tau = self.times
        s = np.arange(1, m + 1) / (m + 1.0)
        t0, td = tau[intervals], tau[intervals + 1] - tau[intervals]
        tc = (t0[:, None] + s[None, :] * td[:, None]).reshape(-1)
        truth = self.evaluate(self.curve_time(tc), False)
        out = {}
        for k in self.kinds:
            ours = truth[k][0]
            spec = self.spec_curve(k, tc)
            if k == "rotation":
                e = rotation_angle(spec, ours / np.linalg.norm(ours, axis=1, keepdims=True))
            else:
                e = np.linalg.norm(spec - ours, axis=1)
            out[k] = e.reshape(len(intervals), m).max(axis=1)
        return out

    def spec_curve(self, kind: str, tau: np.ndarray) -> np.ndarray:
        """The glTF curve of the keys so far at file times ``tau``, as a reader evaluates it: the
        core's sampler (:class:`quatcurve.AnimationClip`), not a second copy of the spec's formulas."""
        from .clip import AnimationClip, ClipChannel

        values = self.values[kind]
        if self.cubic:
            d = self.tangents[kind]
            values = np.stack([d[:, 0], values, d[:, 1]], axis=1)
        interp = "CUBICSPLINE" if self.cubic else "LINEAR"
        clip = AnimationClip.from_channels(["node"], [-1], None, [ClipChannel(0, kind, interp, self.times, values)])
        return clip.local_rotation(tau, 0).as_quat() if kind == "rotation" else clip.local_translation(tau, 0)

    def keys(self, max_error: Dict[str, float]) -> Keys:
        values = {k: v.copy() for k, v in self.values.items()}
        tangents = {k: d.copy() for k, d in self.tangents.items()} if self.cubic else None
        if "rotation" in values:  # each key in the hemisphere of the one before (tangents follow)
            q = values["rotation"]
            flips = np.cumprod(np.where(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0, -1.0, 1.0))
            q[1:] *= flips[:, None]
            if tangents is not None:
                tangents["rotation"][1:] *= flips[:, None, None]
        return Keys(self.times.copy(), values, tangents, max_error)


def place_keys(evaluate: Evaluate, kinds: Sequence[str], domain: Tuple[float, float], initial: np.ndarray,
               shift: float, cubic: bool, tolerances: Optional[Dict[str, float]], max_keys: int,
               loops: Dict[str, bool], corners: Optional[np.ndarray] = None) -> Keys:
    """Keys for channels ``kinds`` ("rotation" and/or "translation") of a curve on ``domain``.

    ``evaluate(t, with_tangents)`` gives, per kind, values (m, w) and (when asked) d/dt (m, w) at
    curve times ``t``. ``initial``: the first key times (file time, float32 values, strictly
    increasing; file time + ``shift`` = curve time, clamped to the domain). ``tolerances``:
    per kind, the largest error allowed (``None``: keep the initial keys, only measure).
    ``corners``: interior curve times where the derivative jumps; each gets a key (at its
    float32 time) with one-sided tangents, so neither interpolation has to chase the corner.
    ``ValueError`` when more than ``max_keys`` keys would be needed or an interval cannot be
    halved in float32.
    """
    ch = _Channels(evaluate, kinds, domain, shift, cubic, loops)
    at = np.full(len(initial), np.nan)
    if corners is not None and len(corners):
        ct = _f32(np.asarray(corners, dtype=float) - shift)
        keep = (ct > initial[0]) & (ct < initial[-1])
        ct, cc = ct[keep], np.asarray(corners, dtype=float)[keep]
        both = np.concatenate([initial, ct])
        tags = np.concatenate([at, cc])
        order = np.argsort(both, kind="stable")
        both, tags = both[order], tags[order]
        first = np.r_[True, np.diff(both) > 0]  # one key per float32 time; a corner wins its time
        group = np.cumsum(first) - 1
        merged = np.full(group[-1] + 1, np.nan)
        has = np.isfinite(tags)
        merged[group[has]] = tags[has]
        initial, at = both[first], merged
    ch.add(initial, at)
    pending = np.arange(len(ch.times) - 1)
    while True:
        if tolerances is not None and len(pending):
            err = ch.errors(pending, CHECKS)
            bad = np.zeros(len(pending), dtype=bool)
            for k in kinds:
                bad |= err[k] > tolerances[k] / SAFETY
            if bad.any():
                pending = _bisect(ch, pending[bad], max_keys, tolerances)
                continue
        everything = np.arange(len(ch.times) - 1)
        err = ch.errors(everything, FINAL_CHECKS)
        worst = {k: float(err[k].max(initial=0.0)) for k in kinds}
        if tolerances is None:
            return ch.keys(worst)
        bad = np.zeros(len(everything), dtype=bool)
        for k in kinds:
            bad |= err[k] > tolerances[k]
        if not bad.any():
            return ch.keys(worst)
        pending = _bisect(ch, everything[bad], max_keys, tolerances)


def _bisect(ch: _Channels, intervals: np.ndarray, max_keys: int, tolerances: Dict[str, float]) -> np.ndarray:
    """Adds the float32 midpoint of each interval; returns the indices of the new intervals."""
    tau = ch.times
    mid = _f32(0.5 * (tau[intervals] + tau[intervals + 1]))
    stuck = (mid <= tau[intervals]) | (mid >= tau[intervals + 1])
    if stuck.any():
        i = int(intervals[np.argmax(stuck)])
        raise ValueError(f"tolerance: the keys at file times {float(tau[i])!r} and {float(tau[i + 1])!r} s are neighbours in "
                         f"float32 (glTF stores float32 times) and the curve still strays more than "
                         f"{_describe(tolerances)} between them: raise tolerance")
    if len(tau) + len(mid) > max_keys:
        raise ValueError(f"tolerance: {_describe(tolerances)} needs more than MAX_ANIMATION_SAMPLES = {max_keys:,} keys "
                         "(the curve turns too fast for it): raise tolerance")
    ch.add(mid)
    pos = np.searchsorted(ch.times, mid)  # each midpoint's key index: intervals pos - 1 and pos are new
    return np.unique(np.concatenate([pos - 1, pos]))


def _describe(tolerances: Dict[str, float]) -> str:
    return " and ".join(f"{v:.3g} {'rad' if k == 'rotation' else '(position units)'}" for k, v in tolerances.items())


def ends_agree(first: np.ndarray, last: np.ndarray, kind: str, scale: float = 1.0) -> bool:
    """Whether a channel's end values are one pose (a loop): rotations within
    ``LOOP_TOLERANCE`` rad, positions within ``LOOP_TOLERANCE × scale``."""
    if kind == "rotation":
        return bool(rotation_angle(first[None], last[None] / np.linalg.norm(last))[0] <= LOOP_TOLERANCE)
    return bool(np.linalg.norm(first - last) <= LOOP_TOLERANCE * scale)
