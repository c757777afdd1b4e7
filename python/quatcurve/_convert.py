"""Conversion of Python arguments to what the native functions take, shared by the Python layer.

Validation of curve data lives in one layer, the Rust core: it checks values (NaN, zero
quaternions, order of times and knots, counts, orders, the domain) and names the argument and the
first offending index. The functions here convert: ``TypeError`` for a wrong type, ``ValueError``
for a wrong shape (which the native functions cannot see once an array is converted). They check
values only where the core does not see the raw input or would name another argument or index
(one rotation or one 3-vector given alone, :func:`as_sorted` for times only Python uses), and the
arguments that never reach the core as written: flags (:func:`as_flag`: only booleans, so
``'no'`` is not true), choices (:func:`as_choice`), real numbers (:func:`as_real`: finite, in
range) and counts beyond 64 bits. :func:`check_alloc` refuses with ``MemoryError`` an output larger
than the free memory before anything is allocated; :func:`frozen` copies what a curve keeps for
pickling. Quaternion arrays are returned scalar-last ``(x, y, z, w)``, float64, C-contiguous.
"""

from __future__ import annotations

import numbers
import os
import re
from typing import Any, Callable, Optional, Tuple

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
    "as_quats",
    "as_quat1",
    "as_finite_quats",
    "as_vec3",
    "as_points",
    "as_times",
    "as_sorted",
    "as_keyframes",
    "as_interval",
    "as_eval_times",
    "as_int",
    "as_count",
    "as_order",
    "as_choice",
    "as_flag",
    "as_real",
    "as_world",
    "as_rotation",
    "as_single_rotation",
    "check_alloc",
    "frozen",
    "reindex_t_error",
    "rename_t_error",
]


def _numeric(x: Any, name: str) -> np.ndarray:
    """``x`` as a float64 array; ``TypeError`` when it is not numeric."""
    if isinstance(x, Rotation):
        raise TypeError(f"{name} must be a numeric array, got a Rotation")
    try:
        arr = np.asarray(x)
    except Exception as e:  # ragged sequences and the like
        raise ValueError(f"{name} could not be read as an array: {e}") from None
    if arr.dtype == object or arr.dtype.kind not in "iuf":  # booleans are not numbers here
        raise TypeError(f"{name} must be a numeric array, got dtype {arr.dtype}")
    if arr.dtype != np.float64:
        check_alloc(8 * arr.size, "{} as float64 ({} values)", name, arr.size)
    return arr.astype(np.float64, copy=False)


def _first(mask: np.ndarray) -> int:
    return int(np.argmax(mask))


def as_quats(rotations: Any, name: str = "rotations", scalar_first: bool = False) -> np.ndarray:
    """``rotations`` (a ``Rotation`` or an ``(n, 4)`` array) as scalar-last quaternions ``(n, 4)``.
    Values (NaN, zero rows) are the core's to check.

    >>> as_quats([[0, 0, 0, 2], [1, 0, 0, 0]])
    array([[0., 0., 0., 2.],
           [1., 0., 0., 0.]])
    >>> as_quats([[0, 0, 0]])
    Traceback (most recent call last):
    ...
    ValueError: rotations must have shape (n, 4) (quaternions), got (1, 3); for rotation vectors use Rotation.from_rotvec
    """
    scalar_first = as_flag(scalar_first, "scalar_first")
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
    if scalar_first:
        arr = arr[:, [1, 2, 3, 0]]
    return np.ascontiguousarray(arr, dtype=np.float64)


def as_finite_quats(rotations: Any, name: str = "rotations", scalar_first: bool = False) -> np.ndarray:
    """:func:`as_quats`, finite and non-zero (checked here: for quaternions the core never sees,
    such as those a writer puts in a file); ``ValueError`` names the first bad row.

    >>> as_finite_quats([[0, 0, 0, 1], [0, 0, 0, 0]], "quats")
    Traceback (most recent call last):
    ...
    ValueError: quats[1] is a zero quaternion
    """
    arr = as_quats(rotations, name, scalar_first)
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        raise ValueError(f"{name}[{_first(bad)}] is not finite (NaN or infinity)")
    zero = ~arr.any(axis=1)
    if zero.any():
        raise ValueError(f"{name}[{_first(zero)}] is a zero quaternion")
    return arr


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
    # Checked here: the core sees this rotation under another name (q_a, q_b) with index 0.
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} is not finite (NaN or infinity)")
    if not arr.any():
        raise ValueError(f"{name} is a zero quaternion")
    return as_quats(arr[None, :], name, scalar_first)[0]


def as_vec3(v: Any, name: str) -> np.ndarray:
    """A finite 3-vector (checked here: the core names a bad rate without its component).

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


def as_times(t: Any, name: str) -> np.ndarray:
    """A 1-D float64 array (times, knots): the core checks its values and order.

    >>> as_times([0, 1, 1], "knots")
    array([0., 1., 1.])
    """
    arr = _numeric(t, name)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    return np.ascontiguousarray(arr)


def as_sorted(t: Any, name: str, strict: bool = True) -> np.ndarray:
    """:func:`as_times`, finite and strictly increasing (``strict``) or non-decreasing: for times
    only the Python layer uses (the core never sees them to check).

    >>> as_sorted([0, 1, 1], "times")
    Traceback (most recent call last):
    ...
    ValueError: times must be strictly increasing: times[2] <= times[1]
    """
    arr = as_times(t, name)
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
    return arr


def as_keyframes(times: Any, rotations: Any, scalar_first: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """Keyframe ``times`` (see :func:`as_times`) and ``rotations`` (see :func:`as_quats`); counts
    and values are the core's to check.

    >>> ts, q = as_keyframes([0, 1], [[0, 0, 0, 1], [0, 0, 1, 0]])
    >>> ts.tolist(), q.shape
    ([0.0, 1.0], (2, 4))
    """
    return as_times(times, "times"), as_quats(rotations, "rotations", scalar_first)


def as_interval(times: Any, name: str = "times") -> Tuple[float, float]:
    """A time interval ``(t0, t1)``; the core checks ``t0 < t1`` and finiteness.

    >>> as_interval((0, 2))
    (0.0, 2.0)
    """
    arr = as_times(times, name)
    if arr.shape != (2,):
        raise ValueError(f"{name} must be (t_start, t_end), got {arr.size} values")
    return float(arr[0]), float(arr[1])


def as_eval_times(t: Any, allow_empty: bool = False) -> Tuple[np.ndarray, bool]:
    """Evaluation times as a C-contiguous float64 array (no copy when already one) and whether
    ``t`` was a scalar. Values (NaN, domain) are checked by the core, which names ``t[i]``.

    >>> as_eval_times(0.5)
    (array(0.5), True)
    """
    if isinstance(t, (float, int)) and not isinstance(t, bool):
        return np.asarray(float(t)), True
    arr = _numeric(t, "t")
    if arr.size == 0 and not allow_empty:
        raise ValueError("t is empty")
    if arr.flags.c_contiguous:  # always so for 0-d (np.ascontiguousarray would make it shape (1,))
        return arr, arr.ndim == 0
    check_alloc(8 * arr.size, "t ({} times) as a contiguous array", arr.size)  # e.g. np.broadcast_to
    return np.ascontiguousarray(arr), False


def as_int(value: Any, name: str) -> int:
    """A Python or numpy integer (not a bool) as ``int``; ``TypeError`` naming ``name`` otherwise.

    >>> as_int(np.int64(3), "order")
    3
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    return int(value)


def as_count(value: Any, name: str) -> int:
    """A non-negative integer (an order, a count): the native functions take it unsigned, so a
    negative one is refused here; upper bounds are the core's.

    >>> as_count(4, "order")
    4
    """
    value = as_int(value, name)
    if value < 0:
        raise ValueError(f"{name} = {value} is out of range (negative)")
    if value > 2**63 - 1:  # the native functions take 64-bit counts
        raise ValueError(f"{name} = {value} is out of range (too large)")
    return value


def as_order(order: Any) -> int:
    """A derivative order (0..3; orders above 3 are refused by the core).

    >>> as_order(2)
    2
    """
    if order.__class__ is int and 0 <= order:  # the common case, at every evaluation
        return order
    return as_count(order, "order")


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


def as_flag(value: Any, name: str) -> bool:
    """A boolean flag (``bool`` or ``numpy.bool_``); anything else, even ``'no'`` or ``1``, is a
    ``TypeError`` naming the flag (``bool('no')`` would be true).

    >>> as_flag(np.bool_(True), "scalar_first")
    True
    >>> as_flag("no", "scalar_first")
    Traceback (most recent call last):
    ...
    TypeError: scalar_first must be True or False, got str 'no'
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise TypeError(f"{name} must be True or False, got {type(value).__name__} {value!r:.40}")


def as_real(value: Any, name: str, low: Optional[float] = None, *, strict: bool = False,
            high: Optional[float] = None) -> float:
    """A finite real number (Python or numpy, or a 0-d numeric array) as ``float``, at least
    ``low`` (greater than ``low`` when ``strict``) and at most ``high``; ``TypeError`` for a
    non-number (a string, a bool, a complex), ``ValueError`` naming ``name`` for NaN, infinity or a
    value out of range.

    >>> as_real(np.float32(0.5), "tolerance", 0.0, strict=True)
    0.5
    >>> as_real(float("nan"), "tolerance")
    Traceback (most recent call last):
    ...
    ValueError: tolerance is not finite (got nan)
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    try:
        x = float(value)
    except OverflowError:  # a Python int beyond the float range
        raise ValueError(f"{name} = {value} is out of range (too large)") from None
    if not np.isfinite(x):
        raise ValueError(f"{name} is not finite (got {x})")
    if low is not None and (x <= low if strict else x < low):
        raise ValueError(f"{name} = {x!r} is out of range (must be {'>' if strict else '>='} {float(low)!r})")
    if high is not None and x > high:
        raise ValueError(f"{name} = {x!r} is out of range (must be <= {float(high)!r})")
    return x


def frozen(x: Any) -> Any:
    """A private, read-only copy of every array in ``x`` (nested in tuples, lists and dicts): what
    a curve keeps for pickling must not change when the user changes the array they passed."""
    if isinstance(x, np.ndarray):
        out = np.array(x, copy=True)
        out.setflags(write=False)
        return out
    if isinstance(x, tuple):
        return tuple(frozen(v) for v in x)
    if isinstance(x, list):
        return [frozen(v) for v in x]
    if isinstance(x, dict):
        return {k: frozen(v) for k, v in x.items()}
    return x


def _available_bytes() -> Optional[int]:
    """The memory a new allocation can use without swapping: Linux's ``MemAvailable`` (free plus
    reclaimable cache), else the free physical pages; ``None`` where neither is known."""
    try:
        with open("/proc/meminfo", "rb") as fh:
            for line in fh:
                if line.startswith(b"MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):  # not POSIX: no check
        return None


#: Requests of at least this many bytes (64 MiB) are checked against the free memory.
_CHECKED_FROM = 1 << 26


def check_alloc(nbytes: int, what: str, *args: Any) -> None:
    """``MemoryError`` before allocating ``nbytes`` for ``what.format(*args)`` (formatted only on
    failure: this sits on every evaluation) when that is more than the free physical memory (an
    allocation the kernel would grant and then kill the process for touching).

    >>> check_alloc(10**30, "t of shape (10**29,)")
    Traceback (most recent call last):
    ...
    MemoryError: t of shape (10**29,) would need 1e+30 bytes, more than the free memory...
    """
    if nbytes < _CHECKED_FROM:  # small requests: not worth reading /proc/meminfo (~0.2 ms)
        return
    avail = _available_bytes()
    if avail is not None and nbytes > avail:
        raise MemoryError(f"{what.format(*args)} would need {float(nbytes):.3g} bytes, more than the free memory "
                          f"({float(avail):.3g} bytes)")


def as_rotation(q: np.ndarray) -> Rotation:
    """The ``Rotation`` of unit quaternions ``q`` (scalar-last, ``(4,)`` or ``(n, 4)``, float64,
    C-contiguous) that the core has just returned: kept as they are, without scipy's normalising
    copy; ``q`` must be an array nobody else holds (it is stored, not copied).

    scipy's documented constructor for that, ``Rotation(q, normalize=False, copy=False)``, spends
    about 12 µs per call whatever the size (array-namespace dispatch, promotion, backend
    selection; scipy 1.17), ten times the rest of ``c(t)`` for one time. So the ``Rotation`` is
    assembled as that constructor would leave it (:func:`_rotation_assembler`, about 0.5 µs);
    where that assembly does not reproduce the constructor exactly (another scipy version), the
    constructor itself is called.

    >>> as_rotation(np.array([0.0, 0.0, 0.6, 0.8])).as_quat()
    array([0. , 0. , 0.6, 0.8])
    """
    if _ASSEMBLE is None:
        return Rotation(q, normalize=False, copy=False)
    if q.ndim == 1:
        return _ASSEMBLE(q.reshape(1, 4), True)
    return _ASSEMBLE(q, False)


def as_single_rotation(q: np.ndarray) -> Rotation:
    """:func:`as_rotation` of the one quaternion in a ``(1, 4)`` array (what a single ``Rotation``
    holds), without the reshape.

    >>> as_single_rotation(np.array([[0.0, 0.0, 0.6, 0.8]])).as_quat()
    array([0. , 0. , 0.6, 0.8])
    """
    if _ASSEMBLE is None:
        return Rotation(q[0], normalize=False, copy=False)
    return _ASSEMBLE(q, True)


def _rotation_assembler() -> Optional[Callable[[np.ndarray, bool], Rotation]]:
    """``make(q2, single)``: a ``Rotation`` holding the ``(n, 4)`` array ``q2`` (``single``: the
    one rotation of a ``(1, 4)`` array), built by setting the attributes that
    ``Rotation(q, normalize=False, copy=False)`` sets: ``_quat`` (the 2-d array), ``_single`` and
    the rest copied from a rotation that constructor built (the array namespace and backend,
    the same for every float64 NumPy array of ``ndim < 3``). Checked here, on a single rotation and
    on a stack, to give the constructor's instance exactly (the same attributes with equal values,
    the same quaternions, pickled state, ``single``, length, inverse and product); ``None`` (use
    the constructor) where it does not or anything raises: scipy's attributes are its own and may
    change between versions.
    """
    try:
        q1 = np.array([0.0, 0.0, 0.6, 0.8])
        qn = np.array([[0.0, 0.0, 0.6, 0.8], [0.48, 0.0, 0.64, 0.6]])  # (unit norms, exactly)
        ref1 = Rotation(q1.copy(), normalize=False, copy=False)
        template = tuple((k, v) for k, v in vars(ref1).items() if k not in ("_quat", "_single"))

        new = Rotation.__new__
        attrs = dict(template)
        if sorted(attrs) == ["_backend", "_xp"]:  # scipy 1.15+
            xp, backend = attrs["_xp"], attrs["_backend"]

            def make(q2: np.ndarray, single: bool) -> Rotation:
                # (named stores: 0.25 µs less per call than the loop below, scipy 1.17)
                r = new(Rotation)
                r._xp = xp
                r._backend = backend
                r._quat = q2
                r._single = single
                return r
        else:
            def make(q2: np.ndarray, single: bool) -> Rotation:
                r = new(Rotation)
                for k, v in template:  # (attribute by attribute: faster than through __dict__)
                    setattr(r, k, v)
                r._quat = q2
                r._single = single
                return r

        def same(a: Any, b: Any) -> bool:
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                return (type(a) is type(b) and a.shape == b.shape and a.dtype == b.dtype
                        and a.flags.c_contiguous == b.flags.c_contiguous and bool(np.array_equal(a, b)))
            return a is b or a == b

        for ref, fast in [(ref1, make(q1.copy().reshape(1, 4), True)),
                          (Rotation(qn.copy(), normalize=False, copy=False), make(qn.copy(), False))]:
            va, vb = vars(fast), vars(ref)
            if set(va) != set(vb) or not all(same(va[k], vb[k]) for k in vb):
                return None
            if fast.single != ref.single or not np.array_equal(fast.as_quat(), ref.as_quat()):
                return None
            fs, rs = fast.__getstate__(), ref.__getstate__()
            if len(fs) != len(rs) or not all(same(a, b) for a, b in zip(fs, rs)):
                return None
            if not (np.array_equal((fast * ref).as_quat(), (ref * ref).as_quat())
                    and np.array_equal(fast.inv().as_quat(), ref.inv().as_quat())):
                return None
            if not ref.single and len(fast) != len(ref):
                return None
        return make
    except Exception:  # any change in scipy's internals: the documented constructor
        return None


#: :func:`_rotation_assembler` of the installed scipy (``None``: its documented constructor).
_ASSEMBLE = _rotation_assembler()


def as_world(frame: Any) -> bool:
    """The rate frame ``"body"`` or ``"world"`` as the native functions' ``world`` flag.

    >>> as_world("world")
    True
    """
    return as_choice(frame, "frame", ("body", "world")) == "world"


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


def rename_t_error(e: ValueError, name: str, core: str = "t") -> ValueError:
    """The core names evaluation times ``t[i]`` (``core``); where the caller passed them as
    another argument (``times``, ``samples``), say ``name[i]`` instead.

    >>> str(rename_t_error(ValueError("t[1] = 9 is outside the domain [0, 1]"), "samples"))
    'samples[1] = 9 is outside the domain [0, 1]'
    """
    msg = str(e)
    if not re.match(re.escape(core) + r"\[\d", msg):
        return e
    return ValueError(name + msg[len(core):])
