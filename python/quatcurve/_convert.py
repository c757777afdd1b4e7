"""Input checking and conversion shared by the Python layer.

Every function here raises ``TypeError`` for a wrong type and ``ValueError`` naming the
argument and the first offending index for a bad value, before anything reaches the native
code. Quaternion arrays are returned scalar-last ``(x, y, z, w)``, float64, C-contiguous.
"""

from __future__ import annotations

import re
from typing import Any, Tuple

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
    "as_quats",
    "as_quat1",
    "as_vec3",
    "as_points",
    "as_times",
    "as_keyframes",
    "as_interval",
    "as_eval_times",
    "as_int",
    "as_order",
    "as_choice",
    "reindex_t_error",
]


def _numeric(x: Any, name: str) -> np.ndarray:
    """``x`` as a float64 array; ``TypeError`` when it is not numeric."""
    if isinstance(x, Rotation):
        raise TypeError(f"{name} must be a numeric array, got a Rotation")
    try:
        arr = np.asarray(x)
    except Exception as e:  # ragged sequences and the like
        raise ValueError(f"{name} could not be read as an array: {e}") from None
    if arr.dtype == object or arr.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    return arr.astype(np.float64, copy=False)


def _first(mask: np.ndarray) -> int:
    return int(np.argmax(mask))


def as_quats(rotations: Any, name: str = "rotations", scalar_first: bool = False) -> np.ndarray:
    """``rotations`` (a ``Rotation`` or an ``(n, 4)`` array) as scalar-last quaternions ``(n, 4)``.

    >>> as_quats([[0, 0, 0, 2], [1, 0, 0, 0]])
    array([[0., 0., 0., 2.],
           [1., 0., 0., 0.]])
    >>> as_quats([[0, 0, 0]])
    Traceback (most recent call last):
    ...
    ValueError: rotations must have shape (n, 4) (quaternions), got (1, 3); for rotation vectors use Rotation.from_rotvec
    """
    if isinstance(rotations, Rotation):
        arr = np.atleast_2d(rotations.as_quat())
        scalar_first = False
    else:
        arr = _numeric(rotations, name)
    if arr.ndim != 2 or arr.shape[1] != 4:
        hint = ""
        if arr.ndim == 2 and arr.shape[1] == 3:
            hint = "; for rotation vectors use Rotation.from_rotvec"
        raise ValueError(f"{name} must have shape (n, 4) (quaternions), got {arr.shape}{hint}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is empty")
    # One fast pass first: a finite, positive squared norm means every entry of the row is finite
    # and one is non-zero. Otherwise (or when the square over- or underflows) check row by row.
    n2 = np.einsum("ij,ij->i", arr, arr)
    if not (np.isfinite(n2).all() and (n2 > 0.0).all()):
        finite = np.isfinite(arr).all(axis=1)
        if not finite.all():
            raise ValueError(f"{name}[{_first(~finite)}] is not finite (NaN or infinity)")
        zero = ~(arr != 0.0).any(axis=1)
        if zero.any():
            raise ValueError(f"{name}[{_first(zero)}] is a zero quaternion")
    if scalar_first:
        arr = arr[:, [1, 2, 3, 0]]
    return np.ascontiguousarray(arr, dtype=np.float64)


def as_quat1(rotation: Any, name: str, scalar_first: bool = False) -> np.ndarray:
    """One rotation (a single ``Rotation`` or a length-4 array) as a scalar-last ``(4,)`` array.

    >>> as_quat1([1, 0, 0, 0], "q", scalar_first=True)
    array([0., 0., 0., 1.])
    """
    if isinstance(rotation, Rotation):
        if not rotation.single:
            raise ValueError(f"{name} must be a single rotation, got {len(rotation)}")
        rotation = rotation.as_quat()
        scalar_first = False
    arr = _numeric(rotation, name)
    if arr.shape != (4,):
        raise ValueError(f"{name} must have shape (4,) (one quaternion), got {arr.shape}")
    try:
        return as_quats(arr[None, :], name, scalar_first)[0]
    except ValueError as e:
        raise ValueError(str(e).replace(f"{name}[0]", name, 1)) from None


def as_vec3(v: Any, name: str) -> np.ndarray:
    """A finite 3-vector.

    >>> as_vec3((0, 0, 1), "omega")
    array([0., 0., 1.])
    """
    arr = _numeric(v, name)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        raise ValueError(f"{name}[{_first(bad)}] is not finite (NaN or infinity)")
    return np.ascontiguousarray(arr)


def as_points(x: Any, name: str, width: int = 3) -> np.ndarray:
    """Finite points as a float64 ``(n, width)`` array (``ValueError`` names the first bad row).

    >>> as_points([[0, 1, 2]], "positions")
    array([[0., 1., 2.]])
    """
    arr = _numeric(x, name)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{name} must have shape (n, {width}), got {arr.shape}")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        raise ValueError(f"{name}[{_first(bad)}] is not finite (NaN or infinity)")
    return np.ascontiguousarray(arr)


def as_times(t: Any, name: str, strict: bool = True) -> np.ndarray:
    """A non-empty finite 1-D array, strictly increasing (``strict``) or non-decreasing.

    >>> as_times([0, 1, 1], "knots", strict=False)
    array([0., 1., 1.])
    >>> as_times([0, 1, 1], "times")
    Traceback (most recent call last):
    ...
    ValueError: times must be strictly increasing: times[2] <= times[1]
    """
    arr = _numeric(t, name)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} is empty")
    bad = ~np.isfinite(arr)
    if bad.any():
        raise ValueError(f"{name}[{_first(bad)}] is not finite (NaN or infinity)")
    d = np.diff(arr)
    wrong = d <= 0 if strict else d < 0
    if wrong.any():
        i = _first(wrong) + 1
        if strict:
            raise ValueError(f"{name} must be strictly increasing: {name}[{i}] <= {name}[{i - 1}]")
        raise ValueError(f"{name} must be non-decreasing: {name}[{i}] < {name}[{i - 1}]")
    return np.ascontiguousarray(arr)


def as_keyframes(
    times: Any, rotations: Any, scalar_first: bool = False, strict: bool = True
) -> Tuple[np.ndarray, np.ndarray]:
    """Keyframe ``times`` (see :func:`as_times`) and as many scalar-last ``rotations`` (see
    :func:`as_quats`), one per time.

    >>> ts, q = as_keyframes([0, 1], [[0, 0, 0, 1], [0, 0, 1, 0]])
    >>> ts.tolist(), q.shape
    ([0.0, 1.0], (2, 4))
    """
    ts = as_times(times, "times", strict=strict)
    q = as_quats(rotations, "rotations", scalar_first)
    if len(q) != ts.size:
        raise ValueError(f"rotations has {len(q)} elements, expected {ts.size} (one per time)")
    return ts, q


def as_interval(times: Any, name: str = "times") -> Tuple[float, float]:
    """A time interval ``(t0, t1)`` with finite ``t0 < t1``.

    >>> as_interval((0, 2))
    (0.0, 2.0)
    """
    arr = as_times(times, name)
    if arr.shape != (2,):
        raise ValueError(f"{name} must be (t_start, t_end), got {arr.size} values")
    return float(arr[0]), float(arr[1])


def as_eval_times(t: Any) -> Tuple[np.ndarray, bool]:
    """Evaluation times as a C-contiguous float64 array (no copy when already one) and whether
    ``t`` was a scalar. Values (NaN, domain) are checked by the core, which names ``t[i]``.

    >>> as_eval_times(0.5)
    (array(0.5), True)
    """
    if isinstance(t, (float, int)) and not isinstance(t, bool):
        return np.asarray(float(t)), True
    arr = _numeric(t, "t")
    if arr.size == 0:
        raise ValueError("t is empty")
    return np.ascontiguousarray(arr), arr.ndim == 0


def as_int(value: Any, name: str) -> int:
    """A Python or numpy integer (not a bool) as ``int``; ``TypeError`` naming ``name`` otherwise.

    >>> as_int(np.int64(3), "order")
    3
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    return int(value)


def as_order(order: Any, low: int = 0, high: int = 3) -> int:
    """An integer derivative order in ``[low, high]``.

    >>> as_order(2)
    2
    """
    order = as_int(order, "order")
    if not low <= order <= high:
        raise ValueError(f"order = {order} is out of range [{low}, {high}]")
    return int(order)


def as_choice(value: Any, name: str, choices: Tuple[str, ...]) -> str:
    """One of ``choices``.

    >>> as_choice("body", "frame", ("body", "world"))
    'body'
    """
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str, one of {choices}, got {type(value).__name__}")
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value


_T_INDEX = re.compile(r"^t\[(\d+)\]")


def reindex_t_error(e: ValueError, shape: Tuple[int, ...]) -> ValueError:
    """The core names times by their flat index; for an N-d ``t`` say ``t[i, j]`` instead.

    >>> str(reindex_t_error(ValueError("t[5] = 9 is outside the domain [0, 1]"), (2, 3)))
    't[1, 2] = 9 is outside the domain [0, 1]'
    """
    msg = str(e)
    m = _T_INDEX.match(msg)
    if m is None or len(shape) < 2:
        return e
    idx = np.unravel_index(int(m.group(1)), shape)
    return ValueError("t[" + ", ".join(str(int(i)) for i in idx) + "]" + msg[m.end():])
