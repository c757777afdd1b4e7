"""Trajectory files in and out: TUM, EuRoC, our CSV and JSON, and gyro samples.

:func:`read_trajectory` and :func:`write_trajectory` read and write timed orientations (and
positions) in four formats, :func:`read_imu` reads gyro and accelerometer samples, and
:func:`to_evo` / :func:`from_evo` convert to and from the evo package's trajectories.

A :class:`Trajectory` holds times, rotations (a scipy ``Rotation``), optional positions and any
other columns of the file. Absolute time stamps (Unix epoch, 1.4·10⁹ s, whose float64 spacing is
0.24 µs) never go through a float: the first stamp is kept exactly as an integer number of
nanoseconds, ``offset_ns``, and ``times`` are the seconds since it (``times[0] == 0``), computed
from the exact stamp differences. Writers put the absolute stamps back, exactly.

Formats (``format=``):

* ``"tum"`` — the TUM RGB-D benchmark's ``timestamp tx ty tz qx qy qz qw``: space-separated, seconds,
  scalar-last quaternions, ``#`` comment lines.
* ``"euroc"`` — the EuRoC MAV dataset's ground truth (``state_groundtruth_estimate0/data.csv``,
  ``vicon0``, ``leica0``): one ``#timestamp [ns],p_RS_R_x [m],...,q_RS_w [],...`` header line,
  integer nanosecond stamps, scalar-first quaternions ``q_RS_w, q_RS_x, q_RS_y, q_RS_z``, positions
  ``p_RS_R_x..z`` when present; every other column (velocities, biases) is kept in
  :attr:`Trajectory.columns` under its name without the unit (``v_RS_R_x``, ``b_w_RS_S_x``, ...).
* ``"csv"`` — our keyframe CSV (:mod:`quatcurve.keyframes`): a header, ``t`` in seconds, the rotation
  as ``qx,qy,qz,qw`` or ``rx,ry,rz`` or, with ``euler="zyx"`` (any scipy ``from_euler`` sequence),
  three angle columns ``e1,e2,e3`` in the sequence's order (``euler_columns=`` to name them,
  ``degrees=True`` for degrees); positions ``x,y,z`` when present; other columns kept.
* ``"json"`` — our keyframe JSON (a list of objects with the CSV's keys). JSON numbers are read as
  float64, so absolute times there are only as exact as a float (CSV, TUM and EuRoC stamps are
  read exactly).
* ``"auto"`` (default) — decided from the text: a ``#timestamp`` header or ``q_RS_w`` column →
  EuRoC; ``[`` or ``{`` → JSON; comma-separated → CSV; space-separated numbers → TUM. A file that
  fails in one format but looks like another says so in its error.

Duplicate stamps (``duplicates=``): ``"raise"`` (default) — an error naming both lines;
``"drop"`` keeps the first row of each stamp; ``"average"`` averages the rows of a stamp (rotations
by scipy's ``Rotation.mean``, positions and other columns arithmetically). Stamps that go backwards
are always an error. Every problem raises :class:`quatcurve.keyframes.KeyframeError` (a
``ValueError``) whose message is ``FILE:LINE:COL: message``.

Constants: ``FORMATS`` (the choices of ``format=``), ``DUPLICATES`` (of ``duplicates=``),
``COLUMNS`` (of :func:`write_trajectory`'s ``columns=``),
``MAX_TRAJECTORY_BYTES`` (files larger than this, 1 GiB, about 10 million rows, are refused
before they are read).

>>> import os, tempfile, quatcurve as qc
>>> tmp = tempfile.TemporaryDirectory()
>>> p = os.path.join(tmp.name, "gt.txt")
>>> _ = open(p, "w").write("# timestamp tx ty tz qx qy qz qw\\n"
...                        "1305031102.175304 1.3 0.6 1.6 0.66 0.62 -0.29 -0.32\\n"
...                        "1305031102.211214 1.3 0.6 1.6 0.66 0.62 -0.29 -0.33\\n")
>>> tr = qc.io.read_trajectory(p)
>>> tr.offset_ns, tr.times.tolist()
(1305031102175304000, [0.0, 0.03591])
>>> tr.stamps_ns().tolist() == [1305031102175304000, 1305031102211214000]
True
>>> tmp.cleanup()
"""

from __future__ import annotations

import json
import math
import os
import re
import tempfile
import warnings
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.spatial.transform import Rotation

from ._convert import as_choice, as_flag, check_alloc
from .keyframes import DECIMAL, KeyframeError, _read_text, parse_keyframes

__all__ = ["Trajectory", "ImuSamples", "read_trajectory", "read_imu", "write_trajectory", "stamp_ns", "to_evo", "from_evo",
           "FORMATS", "DUPLICATES", "COLUMNS", "MAX_TRAJECTORY_BYTES"]

FORMATS = ("auto", "tum", "euroc", "csv", "json")
DUPLICATES = ("raise", "drop", "average")
#: Trajectory files larger than this are refused before they are read (about 10 million rows).
MAX_TRAJECTORY_BYTES = 1 << 30
NS = 10**9

_EUROC_NAME = re.compile(r"\s*#?\s*([^\[\]]*?)\s*(?:\[[^\]]*\])?\s*")


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Timed rotations with optional positions and other columns, as read from a file.

    A frozen dataclass; the arrays are kept as read-only copies (the caller's are never
    modified), and ``len(traj)`` is the number of poses. :func:`read_trajectory` makes one
    from a file and :func:`write_trajectory` writes one.

    Parameters
    ----------
    times : array_like, shape (n,)
        Seconds since the absolute time `offset_ns`, finite and strictly increasing (a file's
        trajectory has ``times[0] == 0``).
    rotations : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
        One rotation per time (a ``Rotation`` of n, or scalar-last quaternions, normalised), as
        the file gives it (TUM and EuRoC files give the rotation from the body frame to the
        world frame).
    positions : array_like, shape (n, 3), optional
        Positions (metres, or the file's unit), finite.
    offset_ns : int, optional
        The absolute time of ``times == 0``, integer nanoseconds (default 0: relative times).
    columns : dict of str to array_like, optional
        Other per-row columns by name (each with n rows), such as EuRoC's velocities and biases.
    _relative_ns, _source, _format : optional
        Set by the readers (the exact stamps in nanoseconds since `offset_ns`, the file and
        line of each row, the format read); leave them out.

    Raises
    ------
    ValueError
        If `times` is not 1-D, not finite (``times[i]``) or not strictly increasing
        (``times[i] ... is not after times[i-1]``), `rotations` does not hold one rotation per
        time, `positions` is not (n, 3) or not finite (``positions[i]``), or a column does not
        have n rows (``columns['name']``).
    TypeError
        If `offset_ns` is not an integer.

    See Also
    --------
    read_trajectory : Read one from a file.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.io import Trajectory
    >>> tr = Trajectory([0.0, 0.5], R.from_rotvec([[0, 0, 0], [0, 0, 1]]), offset_ns=10**18)
    >>> tr
    <Trajectory of 2 poses over 0.5 s from 1000000000000000000 ns>
    >>> tr.stamps_ns().tolist()       # exact absolute stamps
    [1000000000000000000, 1000000000500000000]
    >>> Trajectory([0.0, 0.5], R.identity(3))
    Traceback (most recent call last):
    ...
    ValueError: rotations must hold 2 rotations (one per time), got 3
    """

    times: np.ndarray
    rotations: Rotation
    positions: Optional[np.ndarray] = None
    offset_ns: int = 0
    columns: Dict[str, np.ndarray] = field(default_factory=dict)
    #: exact nanoseconds since ``offset_ns`` when the stamps were read from text (else None)
    _relative_ns: Optional[np.ndarray] = field(default=None, repr=False)
    #: ``(path, line of each row)`` for a trajectory read from a file (error positions)
    _source: Optional[Tuple[str, np.ndarray]] = field(default=None, repr=False)
    #: the format the file was read as (``"tum"``, ``"euroc"``, ...; None when not read from a file)
    _format: Optional[str] = field(default=None, repr=False)

    def __post_init__(self) -> None:
        t = _frozen_float(self.times, "times", 1)
        n = len(t)
        if not np.isfinite(t).all():
            raise ValueError(f"times[{int(np.argmin(np.isfinite(t)))}] is not finite")
        bad = np.nonzero(np.diff(t) <= 0)[0]
        if bad.size:
            i = int(bad[0]) + 1  # plain floats: numpy 2's repr would say np.float64(0.0)
            raise ValueError(f"times[{i}] = {float(t[i])!r} is not after times[{i - 1}] = {float(t[i - 1])!r}")
        rot = self.rotations if isinstance(self.rotations, Rotation) else Rotation.from_quat(np.asarray(self.rotations, float))
        if rot.single or len(rot) != n:
            raise ValueError(f"rotations must hold {n} rotations (one per time), got {1 if rot.single else len(rot)}")
        pos = None
        if self.positions is not None:
            pos = _frozen_float(self.positions, "positions", 2)
            if pos.shape != (n, 3):
                raise ValueError(f"positions must have shape ({n}, 3), got {pos.shape}")
            if not np.isfinite(pos).all():
                raise ValueError(f"positions[{int(np.argmin(np.isfinite(pos).all(axis=1)))}] is not finite")
        if isinstance(self.offset_ns, bool) or not isinstance(self.offset_ns, (int, np.integer)):
            raise TypeError(f"offset_ns must be an integer number of nanoseconds, got {type(self.offset_ns).__name__}")
        cols = {}
        for name, v in dict(self.columns).items():
            a = np.array(v, copy=True)
            if a.shape[:1] != (n,):
                raise ValueError(f"columns[{name!r}] must have {n} rows, got shape {a.shape}")
            a.flags.writeable = False
            cols[str(name)] = a
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "rotations", Rotation.from_quat(rot.as_quat()))  # a copy of the user's
        object.__setattr__(self, "positions", pos)
        object.__setattr__(self, "offset_ns", int(self.offset_ns))
        object.__setattr__(self, "columns", cols)

    def __len__(self) -> int:
        return len(self.times)

    def __repr__(self) -> str:
        span = f"{self.times[-1]:.6g} s" if len(self) else "empty"
        extra = f", columns {sorted(self.columns)}" if self.columns else ""
        return (f"<Trajectory of {len(self)} poses over {span} from {self.offset_ns} ns"
                f"{', with positions' if self.positions is not None else ''}{extra}>")

    def stamps_ns(self) -> np.ndarray:
        """The absolute time stamps as integer nanoseconds.

        Exact for stamps read from text; otherwise ``offset_ns + round(times·10⁹)``.

        Returns
        -------
        ndarray of int64, shape (n,)
            The stamps (ns; Unix epoch for most datasets).

        See Also
        --------
        absolute_times : The same as float64 seconds, for display.

        Examples
        --------
        >>> from scipy.spatial.transform import Rotation as R
        >>> from quatcurve.io import Trajectory
        >>> tr = Trajectory([0.0, 0.005], R.identity(2), offset_ns=1403636579758555392)
        >>> tr.stamps_ns().tolist()      # beyond float64's 0.24 µs at this epoch time
        [1403636579758555392, 1403636579763555392]
        """
        rel = self._relative_ns if self._relative_ns is not None else np.rint(self.times * NS).astype(np.int64)
        return rel + np.int64(self.offset_ns)

    def line_of(self, row: int) -> Optional[Tuple[str, int]]:
        """Where a row of the trajectory came from in the file it was read from.

        Parameters
        ----------
        row : int
            A row index (0-based).

        Returns
        -------
        tuple of (str, int) or None
            ``(path, line)`` (1-based line), or ``None`` for a trajectory not read from a file or
            a row out of range.

        Examples
        --------
        >>> import os, tempfile
        >>> from scipy.spatial.transform import Rotation as R
        >>> from quatcurve.io import Trajectory, read_trajectory
        >>> tmp = tempfile.TemporaryDirectory()
        >>> path = os.path.join(tmp.name, "k.csv")
        >>> _ = open(path, "w").write("t,rx,ry,rz\\n# a comment\\n0,0,0,0\\n1,0,0,1\\n")
        >>> line = read_trajectory(path).line_of(1)
        >>> os.path.basename(line[0]), line[1]
        ('k.csv', 4)
        >>> Trajectory([0, 1], R.identity(2)).line_of(1) is None
        True
        >>> tmp.cleanup()
        """
        if self._source is None or not 0 <= row < len(self._source[1]):
            return None
        return self._source[0], int(self._source[1][row])

    def absolute_times(self) -> np.ndarray:
        """The absolute times in seconds as float64, for display and plotting.

        At Unix-epoch times a float64 resolves only about 0.24 µs: compute with the relative
        ``times`` (or :meth:`stamps_ns`) instead.

        Returns
        -------
        ndarray, shape (n,)
            ``offset_ns / 10⁹ + times`` (s).

        Examples
        --------
        >>> from scipy.spatial.transform import Rotation as R
        >>> from quatcurve.io import Trajectory
        >>> Trajectory([0.0, 0.5], R.identity(2), offset_ns=10**9).absolute_times().tolist()
        [1.0, 1.5]
        """
        return self.offset_ns / NS + self.times


def _frozen_float(a: Any, name: str, ndim: int) -> np.ndarray:
    arr = np.array(a, dtype=np.float64, copy=True)
    if arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    arr.flags.writeable = False
    return arr


# ---------------------------------------------------------------------------------------------
# Tables of text cells


@dataclass
class _Table:
    """The data rows of a delimited file (``sep`` None: whitespace), each with ``width`` fields:
    the rows' text and 1-based line numbers (for error positions) and the header's names."""

    path: str
    names: List[str]
    raw: List[str]
    lines: List[int]
    sep: Optional[str]
    width: int

    def __len__(self) -> int:
        return len(self.raw)

    def fields(self, row: int) -> List[str]:
        r = self.raw[row]
        return r.split() if self.sep is None else [f.strip() for f in r.split(self.sep)]

    def where(self, row: int, col: int) -> Tuple[str, int, int]:
        """``(path, line, column)`` of field ``col`` of data row ``row``."""
        raw = self.raw[row]
        if self.sep is None:
            spans = [m.start() + 1 for m in re.finditer(r"\S+", raw)]
        else:
            spans, pos = [], 1
            for part in raw.split(self.sep):
                spans.append(pos + len(part) - len(part.lstrip()))
                pos += len(part) + 1
        return self.path, self.lines[row], spans[min(col, len(spans) - 1)] if spans else 1

    def error(self, row: int, col: int, message: str) -> KeyframeError:
        return KeyframeError(*self.where(row, col), message)

    def numbers(self) -> np.ndarray:
        """Every field as a finite float64, shape (rows, width); plain decimals only (an error
        names the first field that is not). One C-level parse of the whole table."""
        body = "\n".join(self.raw)
        if self.sep is not None:
            body = body.replace(self.sep, " ")
        check_alloc(len(self.raw) * self.width * 8, "a table of {} rows", len(self.raw))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)  # older numpy warns on trailing junk
                vals = np.fromstring(body, dtype=np.float64, sep=" ") if body.strip() else np.zeros(0)
        except ValueError:  # newer numpy: text it cannot parse
            vals = np.zeros(0)
        plain = vals.size == len(self.raw) * self.width and np.isfinite(vals).all()
        if plain and not _NOT_NUMBER.search(body):  # (each field one number: the count matched)
            return vals.reshape(len(self.raw), self.width)
        for r in range(len(self.raw)):  # the slow path, only to name the first bad field
            for c, f in enumerate(self.fields(r)):
                name = self.names[c] if c < len(self.names) else f"field {c + 1}"
                if not DECIMAL.fullmatch(f):
                    kind = "is not finite" if f.strip().lower().lstrip("+-") in ("nan", "inf", "infinity") else "is not a number"
                    raise self.error(r, c, f"{name} {kind}: {f[:40]!r}")
                if not math.isfinite(float(f)):
                    raise self.error(r, c, f"{name} is not finite: {f!r} (out of the float range)")
        raise AssertionError("unreachable: a bad field was not found")  # pragma: no cover

    def stamps_ns(self, col: int, unit_ns: int, what: str) -> np.ndarray:
        """Field ``col`` of every row as exact integer nanoseconds (int64): decimal text times
        ``unit_ns`` (``unit_ns == 1``: integers only), rounded half-even to the nanosecond
        beyond nine decimals of a second."""
        if self.sep is None:
            text = [r.split(None, col + 1)[col] for r in self.raw]
        else:
            text = [r.split(self.sep, col + 1)[col].strip() for r in self.raw]
        out = np.empty(len(text), dtype=np.int64)
        for r, field_text in enumerate(text):
            try:
                out[r] = stamp_ns(field_text, unit_ns)
            except ValueError as e:
                raise self.error(r, col, f"{what} {e}") from None
        return out


def stamp_ns(text: str, unit_ns: int) -> int:
    """Convert a decimal time stamp to exact integer nanoseconds, never through a float.

    Digits beyond the nanosecond are rounded half-even.

    Parameters
    ----------
    text : str
        A plain decimal number (sign, digits, optional point and exponent).
    unit_ns : int
        The unit of `text` in nanoseconds: ``10**9`` (``quatcurve.io.NS``) for seconds, or 1 for
        integer nanoseconds (then `text` must be an integer).

    Returns
    -------
    int
        The stamp in nanoseconds, within ±2⁶³ (about ±292 years).

    Raises
    ------
    ValueError
        If `text` is not a number, not an integer when ``unit_ns == 1``, or out of range; the
        message is a predicate (``"is not a number: 'abc'"``) for the caller to prefix with the
        field's name.

    Examples
    --------
    >>> from quatcurve.io import stamp_ns
    >>> stamp_ns("1403636579.758555392", 10**9), stamp_ns("-0.5", 10**9), stamp_ns("17", 1)
    (1403636579758555392, -500000000, 17)
    >>> stamp_ns("0.0000000025", 10**9)      # 2.5 ns, half-even
    2
    >>> stamp_ns("1e3", 1)
    Traceback (most recent call last):
    ...
    ValueError: is not an integer number of nanoseconds: '1e3'
    """
    m = _SECONDS.fullmatch(text) if unit_ns == NS else _INTEGER.fullmatch(text)
    if m is not None:  # the common forms, in integer arithmetic
        if unit_ns == 1:
            v = int(text)
        else:
            sign, whole, frac = m.group(1), m.group(2), m.group(3) or ""
            v = int(whole + frac.ljust(9, "0")) * (-1 if sign == "-" else 1)
    else:
        if not DECIMAL.fullmatch(text):
            raise ValueError(f"is not a number: {text[:40]!r}")
        if unit_ns == 1:
            raise ValueError(f"is not an integer number of nanoseconds: {text[:40]!r}")
        try:
            v = int((Decimal(text) * unit_ns).to_integral_value())
        except (InvalidOperation, OverflowError):
            v = 2**63
    if not -(2**63) < v < 2**63:
        raise ValueError(f"is out of range (beyond ±292 years in nanoseconds): {text[:40]!r}")
    return v


_SECONDS = re.compile(r"([+-]?)([0-9]+)(?:\.([0-9]{0,9}))?")
_INTEGER = re.compile(r"[+-]?[0-9]+")
_NOT_NUMBER = re.compile(r"[^0-9eE+.\- \t\n]")


def _split_lines(text: str) -> List[Tuple[int, str]]:
    """``(line number, text)`` of the non-blank, non-comment lines (LF or CRLF)."""
    lines = text.split("\n")
    if "\r" in text:
        lines = [ln[:-1] if ln.endswith("\r") else ln for ln in lines]
    return [(i, ln) for i, ln in enumerate(lines, start=1) if ln.strip() and not ln.lstrip().startswith("#")]


def _table(path: str, text: str, rows: List[Tuple[int, str]], sep: Optional[str], width: int,
           names: List[str]) -> _Table:
    """The table of ``rows``, each of ``width`` fields (an error names the first row that has not)."""
    raw = [r for _, r in rows]
    t = _Table(path, names, raw, [n for n, _ in rows], sep, width)
    counts = [len(r.split()) for r in raw] if sep is None else [r.count(sep) + 1 for r in raw]
    if counts.count(width) != len(counts):
        r = next(i for i, c in enumerate(counts) if c != width)
        got = counts[r]
        described = f"{width} fields ({','.join(names)})" if names else f"{width} fields"
        raise t.error(r, min(got, width), f"expected {described}, got {got}{_hint(text, exclude=None)}")
    return t


# ---------------------------------------------------------------------------------------------
# Format detection


def _first_lines(text: str, k: int = 3) -> List[str]:
    out = []
    for line in text.split("\n"):
        s = line.strip()
        if s:
            out.append(s)
            if len(out) == k:
                break
    return out


def _looks_euroc(first: str) -> bool:
    low = first.lower()
    return ("," in first and low.lstrip("#").strip().startswith("timestamp")) or "q_rs_w" in low


def _sniff(text: str) -> str:
    """The format the text looks like (see the module docs)."""
    lines = _first_lines(text, 50)
    if not lines:
        return "csv"
    if lines[0][:1] in ("[", "{"):
        return "json"
    if any(_looks_euroc(s) for s in lines[:1]):
        return "euroc"
    data = next((s for s in lines if not s.startswith("#")), "")
    if "," in data:
        return "csv"
    if data and all(DECIMAL.fullmatch(f) for f in data.split()):
        return "tum"
    return "csv"


def _hint(text: str, exclude: Optional[str]) -> str:
    """``"; this looks like a F file: format='F'"`` when the text looks like another format."""
    guess = _sniff(text)
    if guess == exclude or exclude is None and guess == "csv":
        return ""
    names = {"tum": "a TUM file (space-separated 'timestamp tx ty tz qx qy qz qw')",
             "euroc": "an EuRoC CSV file ('#timestamp [ns],p_RS_R_x [m],...')", "json": "a JSON file",
             "csv": "a CSV file with a header line"}
    return f"; this looks like {names[guess]}: format={guess!r}"


# ---------------------------------------------------------------------------------------------
# Readers, one per format: each gives (stamps_ns, quats (n, 4) scalar-last, positions or None,
# columns, table-or-None for error positions)


def _unit(quats: np.ndarray, t: Optional[_Table], cols: Sequence[int], blame: str) -> np.ndarray:
    scale = np.abs(quats).max(axis=1) if len(quats) else np.zeros(0)
    zero = np.nonzero(scale == 0)[0]
    if zero.size:
        r = int(zero[0])
        if t is not None:
            raise t.error(r, cols[0], f"zero quaternion {blame}")
        raise ValueError(f"rotations[{r}]: zero quaternion {blame}")
    q = quats / scale[:, None]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _read_tum(path: str, text: str):
    rows = _split_lines(text)
    if not rows:
        raise KeyframeError(path, 1, 1, "no poses: expected lines 'timestamp tx ty tz qx qy qz qw'" + _hint(text, "tum"))
    first = rows[0][1]
    if "," in first:
        raise KeyframeError(path, rows[0][0], first.index(",") + 1,
                            "a TUM file is space-separated, found ','" + _hint(text, "tum"))
    names = ["timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"]
    t = _table(path, text, rows, None, 8, names)
    stamp = t.fields(0)[0]
    if not DECIMAL.fullmatch(stamp):
        raise t.error(0, 0, f"timestamp is not a number: {stamp[:40]!r}{_hint(text, 'tum')}")
    ns = t.stamps_ns(0, NS, "timestamp")
    v = t.numbers()
    return ns, _unit(v[:, 4:8], t, [4, 5, 6, 7], "qx,qy,qz,qw"), v[:, 1:4], {}, t


def _read_euroc(path: str, text: str):
    lines = [(i, ln.rstrip("\r")) for i, ln in enumerate(text.split("\n"), start=1) if ln.strip()]
    if not lines or not _looks_euroc(lines[0][1]):
        at = lines[0][0] if lines else 1
        raise KeyframeError(path, at, 1, "expected the EuRoC header line '#timestamp [ns],p_RS_R_x [m],...,q_RS_w [],...'"
                            + _hint(text, "euroc"))
    header_line, header = lines[0]
    names = [_EUROC_NAME.fullmatch(f).group(1) for f in header.split(",")]
    rows = [(i, ln) for i, ln in lines[1:] if not ln.strip().startswith("#")]
    t = _table(path, text, rows, ",", len(names), names)
    index = {n: j for j, n in enumerate(names)}
    if "timestamp" not in index:
        raise KeyframeError(path, header_line, 1, "the EuRoC header has no 'timestamp' column")
    quat = _euroc_group(names, "q_", "wxyz")
    if quat is None:
        raise KeyframeError(path, header_line, 1, "no quaternion columns q_*_w, q_*_x, q_*_y, q_*_z in the EuRoC header "
                            "(an IMU file has angular rates w_RS_S_*, not orientations)")
    pos = _euroc_group(names, "p_", "xyz")
    if not rows:
        raise KeyframeError(path, header_line, 1, "no poses after the header")
    ns = t.stamps_ns(index["timestamp"], 1, "timestamp")
    used = [index["timestamp"]] + quat + (pos or [])
    v = t.numbers()
    q = _unit(v[:, [quat[1], quat[2], quat[3], quat[0]]], t, quat, "q_w,q_x,q_y,q_z")  # scalar-first in the file
    p = v[:, pos] if pos else None
    columns = {names[j]: v[:, j].copy() for j in range(len(names)) if j not in used}
    return ns, q, p, columns, t


def _euroc_group(names: List[str], prefix: str, axes: str) -> Optional[List[int]]:
    """Indices of the first ``prefix<frame>_<axis>`` columns for every axis of ``axes``, in that order."""
    for j, n in enumerate(names):
        m = re.fullmatch(re.escape(prefix) + r"(\w+)_" + axes[0], n)
        if m:
            want = [f"{prefix}{m.group(1)}_{a}" for a in axes]
            if all(w in names for w in want):
                return [names.index(w) for w in want]
    return None


def _rotation_columns(names: List[str], euler: Optional[str], euler_columns: Optional[Sequence[str]]) -> Tuple[List[str], str]:
    if euler is not None:
        cols = list(euler_columns) if euler_columns is not None else ["e1", "e2", "e3"]
        if len(cols) != 3:
            raise ValueError(f"euler_columns must name 3 columns, got {len(cols)}")
        return cols, "euler"
    if all(c in names for c in ("qx", "qy", "qz", "qw")):
        return ["qx", "qy", "qz", "qw"], "quat"
    if all(c in names for c in ("rx", "ry", "rz")):
        return ["rx", "ry", "rz"], "rotvec"
    return [], ""


def _rotations_from(v: np.ndarray, kind: str, euler: Optional[str], degrees: bool, t: Optional[_Table],
                    cols: Sequence[int]) -> np.ndarray:
    if kind == "quat":
        return _unit(v, t, cols, "qx,qy,qz,qw")
    with np.errstate(all="ignore"):
        rot = Rotation.from_rotvec(v) if kind == "rotvec" else Rotation.from_euler(euler, v, degrees=degrees)
        q = rot.as_quat() if len(v) else np.zeros((0, 4))
    bad = np.nonzero(~np.isfinite(q).all(axis=1))[0]
    if bad.size:
        msg = "rotation vector rx,ry,rz is too large to convert to a quaternion"
        raise t.error(int(bad[0]), cols[0], msg) if t is not None else ValueError(f"rotations[{int(bad[0])}]: {msg}")
    return q


def _read_csv(path: str, text: str, euler: Optional[str], degrees: bool, euler_columns: Optional[Sequence[str]]):
    rows = _split_lines(text)
    if not rows:
        raise KeyframeError(path, 1, 1, "empty file: expected a header line such as t,qx,qy,qz,qw" + _hint(text, "csv"))
    header_line, header = rows[0]
    names = [f.strip() for f in header.split(",")]
    if DECIMAL.fullmatch(re.split(r"[,\s]+", header.strip())[0]):
        raise KeyframeError(path, header_line, 1, "no header line: the first line is data, expected column names "
                            "such as t,qx,qy,qz,qw" + _hint(text, "csv"))
    seen = set()
    for j, n in enumerate(names):
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", n):
            raise KeyframeError(path, header_line, _Table(path, names, [header], [header_line], ",", len(names)).where(0, j)[2],
                                f"bad column name {n[:40]!r} in the header")
        if n in seen:
            raise KeyframeError(path, header_line, 1, f"duplicate column {n!r} in the header")
        seen.add(n)
    if "t" not in names:
        raise KeyframeError(path, header_line, 1, "missing column 't'")
    rot_cols, kind = _rotation_columns(names, euler, euler_columns)
    if not kind:
        raise KeyframeError(path, header_line, 1, "need rotation columns qx,qy,qz,qw (quaternion) or rx,ry,rz "
                            "(rotation vector), or Euler angles e1,e2,e3 with euler='zyx' (any scipy sequence)")
    missing = [c for c in rot_cols if c not in names]
    if missing:
        raise KeyframeError(path, header_line, 1, f"missing column {missing[0]!r} (euler_columns)")
    pos_cols = ["x", "y", "z"] if all(c in names for c in "xyz") else []
    for group in (("x", "y", "z"), ("qx", "qy", "qz", "qw"), ("rx", "ry", "rz")):
        present = [c for c in group if c in names]
        if present and len(present) < len(group) and not (kind == "euler" and group != ("x", "y", "z")):
            missing = next(c for c in group if c not in names)
            raise KeyframeError(path, header_line, 1, f"incomplete columns {','.join(group)}: missing {missing!r}")
    t = _table(path, text, rows[1:], ",", len(names), names)
    if not len(t):
        raise KeyframeError(path, header_line, 1, "no rows after the header")
    index = {n: j for j, n in enumerate(names)}
    ns = t.stamps_ns(index["t"], NS, "t")
    rc = [index[c] for c in rot_cols]
    pc = [index[c] for c in pos_cols]
    v = t.numbers()
    q = _rotations_from(v[:, rc], kind, euler, degrees, t, rc)
    p = v[:, pc] if pc else None
    columns = {n: v[:, j].copy() for j, n in enumerate(names) if j != index["t"] and j not in rc and j not in pc}
    return ns, q, p, columns, t


def _read_json(path: str, text: str, euler: Optional[str], degrees: bool, euler_columns: Optional[Sequence[str]]):
    if euler is not None:
        raise ValueError("euler: Euler-angle columns are read from CSV files; convert JSON keyframes with "
                         "scipy's Rotation.from_euler")
    k = parse_keyframes(text, path, "json")
    ns = np.array([_float_ns(x) for x in k.t.tolist()], dtype=np.int64)
    columns = {"wx": k.omega[:, 0], "wy": k.omega[:, 1], "wz": k.omega[:, 2]} if k.omega is not None else {}
    return ns, k.quats, k.xyz, columns, k


def _float_ns(x: float) -> int:
    """The float ``x`` seconds as the nearest integer nanosecond (exactly, through its decimal value)."""
    return int((Decimal(x) * NS).to_integral_value())


def read_trajectory(path: Any, format: str = "auto", duplicates: str = "raise", *, euler: Optional[str] = None,
                    degrees: bool = False, euler_columns: Optional[Sequence[str]] = None) -> Trajectory:
    """Read a trajectory file: TUM, EuRoC, our keyframe CSV or JSON.

    The formats, their detection, the exact time stamps and the handling of duplicate stamps
    are described in :mod:`quatcurve.io`. Files larger than ``MAX_TRAJECTORY_BYTES`` (1 GiB)
    are refused before they are read.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    format : {"auto", "tum", "euroc", "csv", "json"}, optional
        The format; ``"auto"`` (default) decides from the text.
    duplicates : {"raise", "drop", "average"}, optional
        What to do with rows that share a stamp: an error naming both lines (default), keep
        the first, or average them (rotations by ``Rotation.mean``).
    euler : str, optional
        For CSV: read the rotation from three Euler-angle columns in this scipy ``from_euler``
        sequence (such as ``"zyx"``, or ``"ZYX"`` for intrinsic rotations).
    degrees : bool, optional
        The Euler angles are in degrees (default radians).
    euler_columns : sequence of 3 str, optional
        The Euler-angle columns' names, in the sequence's order (default ``e1, e2, e3``).

    Returns
    -------
    Trajectory
        ``times`` in seconds since the exact first stamp ``offset_ns``, the rotations,
        positions when the file has them, and the file's other columns.

    Raises
    ------
    quatcurve.keyframes.KeyframeError
        A ``ValueError`` whose message is ``FILE:LINE:COL: message`` (``FILE: message`` for the
        file as a whole) if the file cannot be read, is too large or not UTF-8, is malformed
        (a missing or incomplete column group, a field that is not a finite number, a row of
        the wrong length, a zero quaternion), or its stamps go backwards or repeat (with
        ``duplicates="raise"``). A file that looks like another format says so in the message.
    ValueError
        If `format`, `duplicates` or `euler` is not a valid choice, or `euler` is given for a
        JSON file.
    TypeError
        If `euler` is not a str.

    See Also
    --------
    write_trajectory : The reverse.
    read_imu : Gyro samples.
    quatcurve.BSpline.fit : A smooth curve through noisy orientations.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.io import read_trajectory
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "k.csv")
    >>> _ = open(path, "w").write("t,e1,e2,e3\\n0,0,0,0\\n1,90,0,0\\n")
    >>> tr = read_trajectory(path, euler="zyx", degrees=True)
    >>> tr.rotations[1].as_rotvec().round(6).tolist()     # 90° about z
    [0.0, 0.0, 1.570796]

    A repeated stamp is an error naming both lines, unless asked otherwise:

    >>> _ = open(path, "w").write("t,rx,ry,rz\\n0,0,0,0\\n0,0,0,0.2\\n1,0,0,1\\n")
    >>> read_trajectory(path)
    Traceback (most recent call last):
    ...
    quatcurve.keyframes.KeyframeError: ...k.csv:3:1: duplicate time stamp: the same as line 2 (1 duplicate in the file; duplicates='drop' keeps the first, 'average' averages them)
    >>> read_trajectory(path, duplicates="average").rotations[0].as_rotvec().round(6).tolist()
    [0.0, 0.0, 0.1]
    >>> tmp.cleanup()
    """
    fmt = as_choice(format, "format", FORMATS)
    dup = as_choice(duplicates, "duplicates", DUPLICATES)
    deg = as_flag(degrees, "degrees")
    if euler is not None:
        if not isinstance(euler, str):
            raise TypeError(f"euler must be a scipy Euler sequence such as 'zyx', got {type(euler).__name__}")
        try:
            Rotation.from_euler(euler, [0.0, 0.0, 0.0])
        except ValueError as e:
            raise ValueError(f"euler: {e}") from None
    p = os.fspath(path)
    text = _read_text(p, MAX_TRAJECTORY_BYTES, "trajectory")
    if fmt == "auto":
        fmt = _sniff(text)
    if fmt == "tum":
        ns, q, pos, columns, where = _read_tum(p, text)
    elif fmt == "euroc":
        ns, q, pos, columns, where = _read_euroc(p, text)
    elif fmt == "csv":
        ns, q, pos, columns, where = _read_csv(p, text, euler, deg, euler_columns)
    else:
        ns, q, pos, columns, where = _read_json(p, text, euler, deg, euler_columns)
    return _assemble(ns, q, pos, columns, where, dup, fmt)


def _line_of(where: Any, r: int) -> Tuple[str, int, int]:
    return where.where(r, 0) if isinstance(where, _Table) else where.where(r, "t")


def _assemble(ns: np.ndarray, q: np.ndarray, pos: Optional[np.ndarray], columns: Dict[str, np.ndarray],
              where: Any, dup: str, fmt: str) -> Trajectory:
    d = np.diff(ns)
    back = np.nonzero(d < 0)[0]
    if back.size:
        r = int(back[0]) + 1
        path, line, col = _line_of(where, r)
        prev = _line_of(where, r - 1)[1]
        raise KeyframeError(path, line, col, f"time stamp goes backwards: before the one on line {prev}")
    lines = np.array(where.lines if isinstance(where, _Table) else [p["t"][0] for p in where.positions], dtype=np.int64)
    same = np.nonzero(d == 0)[0]
    if same.size and dup == "raise":
        r = int(same[0]) + 1
        path, line, col = _line_of(where, r)
        prev = _line_of(where, r - 1)[1]
        raise KeyframeError(path, line, col, f"duplicate time stamp: the same as line {prev} "
                            f"({same.size} duplicate{'s' if same.size > 1 else ''} in the file; "
                            f"duplicates='drop' keeps the first, 'average' averages them)")
    if same.size:
        first = np.concatenate(([True], d != 0))
        starts = np.nonzero(first)[0]
        if dup == "drop":
            keep = starts
            q = q[keep]
            pos = None if pos is None else pos[keep]
            columns = {k: v[keep] for k, v in columns.items()}
        else:
            q, pos, columns = _average(starts, len(ns), q, pos, columns)
        ns, lines = ns[starts], lines[starts]
    rel = ns - ns[0]
    return Trajectory(rel / NS, Rotation.from_quat(q), pos, int(ns[0]), columns, _readonly(rel),
                      (where.path, _readonly(lines)), fmt)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a


def _average(starts: np.ndarray, n: int, q: np.ndarray, pos: Optional[np.ndarray], columns: Dict[str, np.ndarray]):
    """Row groups ``[starts[i], starts[i+1])`` averaged (rotations by ``Rotation.mean``)."""
    ends = np.append(starts[1:], n)
    q_out = q[starts].copy()
    for i in np.nonzero(ends - starts > 1)[0]:
        a, b = starts[i], ends[i]
        q_out[i] = Rotation.from_quat(q[a:b]).mean().as_quat()
    counts = (ends - starts)[:, None]
    pos_out = None if pos is None else np.add.reduceat(pos, starts, axis=0) / counts
    cols = {k: np.add.reduceat(v, starts, axis=0) / counts[:, 0] for k, v in columns.items()}
    return q_out, pos_out, cols


@dataclass(frozen=True, eq=False)
class ImuSamples:
    """Gyro (and accelerometer) samples, as :func:`read_imu` returns them.

    A frozen dataclass.

    Parameters
    ----------
    times : ndarray, shape (n,)
        Seconds since the absolute time `offset_ns`, strictly increasing (``times[0] == 0``).
    angular_velocity : ndarray, shape (n, 3)
        Body angular velocity (rad/s), the gyro's reading in the sensor frame.
    acceleration : ndarray, shape (n, 3) or None
        Accelerometer readings (m/s²), when the file has them.
    offset_ns : int
        The absolute time of the first sample, integer nanoseconds.
    _relative_ns : ndarray of int64, shape (n,)
        The exact stamps in nanoseconds since `offset_ns`, as read.

    See Also
    --------
    quatcurve.BSpline.fit : Fits orientations with gyro samples.

    Examples
    --------
    >>> import numpy as np
    >>> from quatcurve.io import ImuSamples
    >>> imu = ImuSamples(np.array([0.0, 0.005]), np.array([[0.1, 0, 0], [0.2, 0, 0]]), None,
    ...                  10**18, np.array([0, 5_000_000]))
    >>> imu.stamps_ns().tolist()
    [1000000000000000000, 1000000000005000000]
    """

    times: np.ndarray
    angular_velocity: np.ndarray
    acceleration: Optional[np.ndarray]
    offset_ns: int
    _relative_ns: np.ndarray = field(repr=False)

    def stamps_ns(self) -> np.ndarray:
        """The absolute time stamps as integer nanoseconds (exact, as read).

        Returns
        -------
        ndarray of int64, shape (n,)
            ``offset_ns`` plus the exact relative stamps.

        Examples
        --------
        >>> import numpy as np
        >>> from quatcurve.io import ImuSamples
        >>> imu = ImuSamples(np.array([0.0, 0.005]), np.zeros((2, 3)), None, 7, np.array([0, 5_000_000]))
        >>> imu.stamps_ns().tolist()
        [7, 5000007]
        """
        return self._relative_ns + np.int64(self.offset_ns)


def read_imu(path: Any, format: str = "auto") -> ImuSamples:
    """Read gyro (and accelerometer) samples from an EuRoC IMU file or a CSV file.

    Two layouts: the EuRoC ``imu0/data.csv`` one (``#timestamp [ns],w_RS_S_x [rad s^-1],...,
    a_RS_S_x [m s^-2],...``: integer nanosecond stamps, body angular velocity, then
    acceleration), or a CSV with a header ``t,wx,wy,wz[,ax,ay,az]`` (``t`` in seconds). Stamps
    are read exactly (as :func:`read_trajectory` does) and must increase strictly.

    Parameters
    ----------
    path : str or os.PathLike
        The file (at most ``MAX_TRAJECTORY_BYTES``).
    format : {"auto", "euroc", "csv"}, optional
        The layout; ``"auto"`` (default) decides from the header line.

    Returns
    -------
    ImuSamples
        ``times`` since the first stamp ``offset_ns``, ``angular_velocity`` (rad/s) and
        ``acceleration`` (m/s², or ``None``).

    Raises
    ------
    quatcurve.keyframes.KeyframeError
        A ``ValueError`` whose message is ``FILE:LINE:COL: message`` if the file cannot be read,
        is empty, lacks the stamp or gyro columns, has a field that is not a finite number or
        a row of the wrong length, or its stamps do not increase strictly.
    ValueError
        If `format` is not one of the choices.

    See Also
    --------
    read_trajectory : Orientations.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.io import read_imu
    >>> tmp = tempfile.TemporaryDirectory()
    >>> p = os.path.join(tmp.name, "imu.csv")
    >>> _ = open(p, "w").write("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1]\\n"
    ...                        "1403636579758555392,0.1,0,0\\n1403636579763555392,0.2,0,0\\n")
    >>> imu = read_imu(p)
    >>> imu.offset_ns, imu.times.tolist(), imu.angular_velocity[:, 0].tolist()
    (1403636579758555392, [0.0, 0.005], [0.1, 0.2])
    >>> tmp.cleanup()
    """
    fmt = as_choice(format, "format", ("auto", "euroc", "csv"))
    p = os.fspath(path)
    text = _read_text(p, MAX_TRAJECTORY_BYTES, "IMU")
    rows = _split_lines(text)
    lines = [(i, ln.rstrip("\r")) for i, ln in enumerate(text.split("\n"), start=1) if ln.strip()]
    if not lines:
        raise KeyframeError(p, 1, 1, "empty file: expected an IMU header line")
    header_line, header = lines[0]
    if fmt == "auto":
        fmt = "euroc" if _looks_euroc(header) else "csv"
    if fmt == "euroc":
        names = [_EUROC_NAME.fullmatch(f).group(1) for f in header.split(",")]
        rows = [(i, ln) for i, ln in lines[1:] if not ln.strip().startswith("#")]
        gyro, acc, stamp, unit = _euroc_group(names, "w_", "xyz"), _euroc_group(names, "a_", "xyz"), "timestamp", 1
    else:
        names = [f.strip() for f in header.split(",")]
        rows = rows[1:]
        gyro = [names.index(c) for c in ("wx", "wy", "wz")] if all(c in names for c in ("wx", "wy", "wz")) else None
        acc = [names.index(c) for c in ("ax", "ay", "az")] if all(c in names for c in ("ax", "ay", "az")) else None
        stamp, unit = "t", NS
    if stamp not in names:
        raise KeyframeError(p, header_line, 1, f"missing column {stamp!r} in the IMU header")
    if gyro is None:
        want = "w_RS_S_x, w_RS_S_y, w_RS_S_z" if fmt == "euroc" else "wx, wy, wz"
        raise KeyframeError(p, header_line, 1, f"no gyro columns {want} in the IMU header")
    t = _table(p, text, rows, ",", len(names), names)
    if not len(t):
        raise KeyframeError(p, header_line, 1, "no samples after the header")
    ns = t.stamps_ns(names.index(stamp), unit, stamp)
    bad = np.nonzero(np.diff(ns) <= 0)[0]
    if bad.size:
        r = int(bad[0]) + 1
        raise t.error(r, names.index(stamp), f"IMU time stamps must increase strictly (line {t.lines[r - 1]} has the same or a later one)")
    v = t.numbers()
    rel = ns - ns[0]
    return ImuSamples(rel / NS, v[:, gyro], v[:, acc] if acc else None, int(ns[0]), _readonly(rel))


# ---------------------------------------------------------------------------------------------
# Writers


def _stamp_text(ns: np.ndarray) -> List[str]:
    """Absolute stamps as exact decimal seconds (nine decimals, trailing zeros dropped)."""
    out = []
    for v in ns.tolist():
        sign = "-" if v < 0 else ""
        s, f = divmod(abs(v), NS)
        frac = f"{f:09d}".rstrip("0")
        out.append(f"{sign}{s}.{frac}" if frac else f"{sign}{s}")
    return out


def _fmt(a: np.ndarray) -> List[List[str]]:
    return [[repr(x) for x in row] for row in a.tolist()]


#: The choices of :func:`write_trajectory`'s ``columns=``.
COLUMNS = ("raise", "drop")
_COLUMN_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
#: Names the CSV reader gives a meaning (time, rotation, position groups): never an extra column.
_CSV_NAMES = frozenset(("t", "x", "y", "z", "qx", "qy", "qz", "qw", "rx", "ry", "rz"))
_OMEGA = ("wx", "wy", "wz")


def _extra_columns(traj: Trajectory, fmt: str, taken: Sequence[str], mode: str) -> List[Tuple[str, np.ndarray]]:
    """``traj.columns`` as ``(name, (n,) floats)`` for a file of format ``fmt``, whose own
    columns are ``taken``: a column the format cannot hold so that :func:`read_trajectory` gives
    it back is a ``ValueError`` naming it (``mode == "raise"``) or left out (``"drop"``); values
    that are not finite are always an error (the reader refuses them)."""
    out: List[Tuple[str, np.ndarray]] = []
    refused: List[Tuple[str, str]] = []
    for name, v in traj.columns.items():
        where = f"traj.columns[{name!r}]"
        try:
            a = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"{where} must be numeric, got dtype {np.asarray(v).dtype}") from None
        if fmt == "tum":
            why = "a TUM file has no other columns than the pose"
        elif fmt == "json" and name not in _OMEGA:
            why = "a JSON keyframe file keeps no other keys than wx, wy, wz (the reader ignores the rest)"
        elif a.ndim > 2 or (a.ndim == 2 and a.shape[1] != 1):
            why = (f"it has {int(np.prod(a.shape[1:]))} values per row (shape {a.shape}), and a {fmt.upper()} file "
                   "holds one number per column: split it into columns of one value each")
        elif not _COLUMN_NAME.fullmatch(name):
            why = "not a column name the reader accepts (letters, digits and _, not starting with a digit)"
        elif name in taken:
            why = f"the {fmt.upper()} file has a column of its own by this name"
        else:
            why = ""
        if why:
            refused.append((name, why))
            continue
        a = a.reshape(len(traj))
        bad = ~np.isfinite(a)
        if bad.any():
            raise ValueError(f"{where}[{int(np.argmax(bad))}] is not finite (NaN or infinity; the reader refuses it)")
        out.append((name, a))
    got = [n for n, _ in out if n in _OMEGA]
    if fmt == "json" and 0 < len(got) < 3:  # the reader's angular velocity: all three or none
        missing = [n for n in _OMEGA if n not in got]
        refused += [(n, f"a JSON keyframe file holds wx, wy, wz together, and {missing[0]!r} is missing") for n in got]
        out = [(n, a) for n, a in out if n not in _OMEGA]
    if refused and mode == "raise":
        name, why = refused[0]
        raise ValueError(f"traj.columns[{name!r}]: {why}; nothing was written (give columns='drop' to write the file "
                         f"without {'it' if len(refused) == 1 else f'the {len(refused)} columns it cannot hold'})")
    return out


def write_trajectory(path: Any, traj: Trajectory, format: str = "auto", *, euler: Optional[str] = None,
                     degrees: bool = False, columns: str = "raise") -> None:
    """Write a trajectory file with its absolute stamps, exactly as read.

    Stamps are written from the exact integer nanoseconds (:meth:`Trajectory.stamps_ns`), and
    numbers as the shortest decimals that read back to the same float64 (JSON stamps are
    float64 seconds, as exact as a float). The file is written whole or not at all: a
    temporary file in the same folder is renamed over `path`.

    Layouts: TUM ``timestamp tx ty tz qx qy qz qw``; EuRoC ``#timestamp [ns],p_RS_R_x
    [m],...,q_RS_w [],...`` (scalar-first) plus ``traj.columns``; CSV ``t,qx,qy,qz,qw[,x,y,z]``
    plus ``traj.columns``, or ``t,e1,e2,e3[,...]`` with `euler`; JSON a list of objects with the
    CSV's keys, plus ``wx, wy, wz`` when ``traj.columns`` has them.

    Nothing is dropped silently: every column of ``traj.columns`` is written, or, where the format
    cannot hold it so that :func:`read_trajectory` gives it back, the call raises (or, with
    ``columns="drop"``, writes the file without it).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced if it exists).
    traj : Trajectory
        The trajectory.
    format : {"auto", "tum", "euroc", "csv", "json"}, optional
        The format; ``"auto"`` (default) by the suffix: ``.json`` JSON, ``.csv`` CSV, otherwise
        TUM.
    euler : str, optional
        For CSV: write the rotation as Euler angles ``e1,e2,e3`` in this scipy ``as_euler``
        sequence (such as ``"zyx"``).
    degrees : bool, optional
        Write the Euler angles in degrees (default radians).
    columns : {"raise", "drop"}, optional
        What to do with a column of ``traj.columns`` the format cannot hold (see Notes):
        ``"raise"`` (default) a ``ValueError`` naming it, ``"drop"`` write the file without it
        (say, to convert a EuRoC file with velocities and biases to TUM).

    Raises
    ------
    ValueError
        If `format` or `columns` is not one of the choices, `euler` is given for another format
        than CSV, a TUM or EuRoC file is asked for a trajectory without positions (zeros are not
        invented), `traj` is empty, two stamps are the same in the file (``traj.times[i]``: closer
        than a nanosecond, or than a float64 absolute time in JSON), a column cannot be held by
        the format (``traj.columns['name']``, unless ``columns="drop"``), or a column's value is
        not finite (``traj.columns['name'][i]``).
    TypeError
        If `traj` is not a :class:`Trajectory`, or a column is not numeric.
    OSError
        If the file cannot be written (nothing is left behind).

    See Also
    --------
    read_trajectory : The reverse.

    Notes
    -----
    What each format holds of ``traj.columns`` (what :func:`read_trajectory` gives back): TUM
    none; JSON only ``wx, wy, wz``, all three (the keyframe reader's angular velocity; other keys
    are ignored by the reader); CSV and EuRoC any column of one number per row (shape (n,) or
    (n, 1)) whose name is a plain identifier and not one of the file's own columns (for CSV
    neither ``t``, ``x, y, z``, ``qx, qy, qz, qw`` nor ``rx, ry, rz``). A column of several
    values per row is refused rather than split, as the reader would return the parts as
    separate columns.

    Examples
    --------
    >>> import os, tempfile
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.io import Trajectory, read_trajectory, write_trajectory
    >>> tmp = tempfile.TemporaryDirectory()
    >>> p = os.path.join(tmp.name, "out.csv")
    >>> tr = Trajectory([0, 0.25], R.from_rotvec([[0, 0, 0], [0, 0, 1]]), offset_ns=1403636579758555392)
    >>> write_trajectory(p, tr)
    >>> print(open(p).read())
    t,qx,qy,qz,qw
    1403636579.758555392,0.0,0.0,0.0,1.0
    1403636580.008555392,0.0,0.0,0.479425538604203,0.8775825618903728
    <BLANKLINE>
    >>> bool((read_trajectory(p).stamps_ns() == tr.stamps_ns()).all())   # exact
    True
    >>> tmp.cleanup()
    """
    if not isinstance(traj, Trajectory):
        raise TypeError(f"traj must be a quatcurve.io.Trajectory, got {type(traj).__name__}")
    fmt = as_choice(format, "format", FORMATS)
    deg = as_flag(degrees, "degrees")
    mode = as_choice(columns, "columns", COLUMNS)
    p = os.fspath(path)
    if fmt == "auto":
        low = p.lower()
        fmt = "json" if low.endswith(".json") else "csv" if low.endswith(".csv") else "tum"
    if euler is not None and fmt != "csv":
        raise ValueError(f"euler: Euler-angle columns are written to CSV files only (format={fmt!r})")
    if fmt in ("tum", "euroc") and traj.positions is None:
        raise ValueError(f"traj has no positions, and a {fmt.upper()} file needs them (write format='csv' or 'json')")
    if not len(traj):
        raise ValueError("traj has no poses, and a trajectory file needs at least one (the reader refuses an empty one)")
    ns = traj.stamps_ns()
    same = np.diff(ns) <= 0
    if same.any():  # times closer than half a nanosecond: the reader would refuse the duplicate
        i = int(np.argmax(same)) + 1
        raise ValueError(f"traj.times[{i}] and traj.times[{i - 1}] are the same stamp in nanoseconds ({int(ns[i])}), "
                         "the resolution of trajectory files")
    q = traj.rotations.as_quat()
    if fmt == "tum":
        _extra_columns(traj, fmt, (), mode)
        lines = ["# timestamp tx ty tz qx qy qz qw"]
        body = np.hstack([traj.positions, q])
        lines += [" ".join([s] + row) for s, row in zip(_stamp_text(ns), _fmt(body))]
    elif fmt == "euroc":
        own = ["timestamp", "p_RS_R_x", "p_RS_R_y", "p_RS_R_z", "q_RS_w", "q_RS_x", "q_RS_y", "q_RS_z"]
        extra = _extra_columns(traj, fmt, own, mode)
        names = ["#timestamp [ns]", "p_RS_R_x [m]", "p_RS_R_y [m]", "p_RS_R_z [m]",
                 "q_RS_w []", "q_RS_x []", "q_RS_y []", "q_RS_z []"] + [n for n, _ in extra]
        body = np.column_stack([traj.positions, q[:, [3, 0, 1, 2]]] + [a for _, a in extra])
        lines = [",".join(names)] + [",".join([str(s)] + row) for s, row in zip(ns.tolist(), _fmt(body))]
    elif fmt == "csv":
        if euler is not None:
            names, rot = ["e1", "e2", "e3"], traj.rotations.as_euler(euler, degrees=deg)
        else:
            names, rot = ["qx", "qy", "qz", "qw"], q
        cols = [rot]
        if traj.positions is not None:
            names += ["x", "y", "z"]
            cols.append(traj.positions)
        for k, a in _extra_columns(traj, fmt, _CSV_NAMES | set(names), mode):
            names.append(k)
            cols.append(a[:, None])
        lines = [",".join(["t"] + names)] + [",".join([s] + row) for s, row in zip(_stamp_text(ns), _fmt(np.hstack(cols)))]
    else:
        rows = []
        extra = _extra_columns(traj, fmt, (), mode)
        t_abs = [float(Decimal(v) / NS) for v in ns.tolist()]
        same = np.diff(t_abs) <= 0
        if same.any():  # JSON stamps are float64 seconds
            i = int(np.argmax(same)) + 1
            raise ValueError(f"traj.times[{i}] and traj.times[{i - 1}] are the same float64 absolute time in JSON "
                             f"({t_abs[i]!r} s; stamps {int(ns[i - 1])} and {int(ns[i])} ns): write CSV, TUM or "
                             "EuRoC, which keep exact stamps")
        for i in range(len(traj)):
            row = {"t": t_abs[i], "qx": q[i, 0], "qy": q[i, 1], "qz": q[i, 2], "qw": q[i, 3]}
            if traj.positions is not None:
                row.update(x=traj.positions[i, 0], y=traj.positions[i, 1], z=traj.positions[i, 2])
            row.update((k, a[i]) for k, a in extra)
            rows.append({k: float(v) for k, v in row.items()})
        lines = [json.dumps(rows, indent=0)]
    _write_atomic(p, "\n".join(lines) + "\n")


def _write_atomic(path: str, text: str) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".quatcurve-", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


# ---------------------------------------------------------------------------------------------
# evo interop (optional: pip install quatcurve[evo])


def to_evo(traj: Trajectory) -> Any:
    """Convert a trajectory to the evo package's ``PoseTrajectory3D``.

    evo keeps float64 absolute seconds and scalar-first quaternions; its stamps resolve only
    about 0.24 µs at Unix-epoch times. A ``PoseTrajectory3D`` holds poses only: ``traj.columns``
    are not carried over (keep them from `traj`). Needs the optional ``evo`` package
    (``pip install quatcurve[evo]``).

    Parameters
    ----------
    traj : Trajectory
        A trajectory with positions.

    Returns
    -------
    evo.core.trajectory.PoseTrajectory3D
        The same poses, stamps as ``traj.absolute_times()``.

    Raises
    ------
    ValueError
        If `traj` has no positions (evo needs them).
    ImportError
        If evo is not installed.

    See Also
    --------
    from_evo : The reverse.

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.io import Trajectory, to_evo
    >>> tr = Trajectory([0, 1], R.from_rotvec([[0, 0, 0], [0, 0, 1]]), [[0, 0, 0], [1, 0, 0]], 10**9)
    >>> e = to_evo(tr)
    >>> e.timestamps.tolist(), e.orientations_quat_wxyz[1].round(6).tolist()   # scalar first
    ([1.0, 2.0], [0.877583, 0.0, 0.0, 0.479426])
    """
    from evo.core.trajectory import PoseTrajectory3D

    if traj.positions is None:
        raise ValueError("traj has no positions, and evo's PoseTrajectory3D needs them")
    return PoseTrajectory3D(positions_xyz=np.array(traj.positions), orientations_quat_wxyz=traj.rotations.as_quat(scalar_first=True),
                            timestamps=traj.absolute_times())


def from_evo(evo_traj: Any) -> Trajectory:
    """Convert an evo ``PoseTrajectory3D`` to a :class:`Trajectory`.

    evo's float64 absolute stamps are rounded to the nearest nanosecond (through their exact
    decimal value); at Unix-epoch times they carry only about 0.24 µs, so a round trip through
    evo moves stamps by up to that much.

    Parameters
    ----------
    evo_traj : evo.core.trajectory.PoseTrajectory3D
        The trajectory (its ``timestamps``, ``positions_xyz`` and ``orientations_quat_wxyz``).

    Returns
    -------
    Trajectory
        ``offset_ns`` the first stamp, the positions and scalar-last rotations.

    Raises
    ------
    ValueError
        If the stamps do not increase strictly, or the poses are malformed (as
        :class:`Trajectory` checks them).

    See Also
    --------
    to_evo : The reverse.

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.io import Trajectory, from_evo, to_evo
    >>> tr = Trajectory([0, 0.5], R.from_rotvec([[0, 0, 0], [0, 0, 1]]), [[0, 0, 0], [1, 0, 0]], 10**9)
    >>> back = from_evo(to_evo(tr))
    >>> back.stamps_ns().tolist(), back.rotations[1].as_rotvec().round(6).tolist()
    ([1000000000, 1500000000], [0.0, 0.0, 1.0])
    """
    stamps = np.asarray(getattr(evo_traj, "timestamps"), float)
    ns = np.array([_float_ns(x) for x in stamps.tolist()], dtype=np.int64)
    q = np.asarray(evo_traj.orientations_quat_wxyz, float)[:, [1, 2, 3, 0]]
    rel = ns - ns[0]
    return Trajectory(rel / NS, Rotation.from_quat(q), np.asarray(evo_traj.positions_xyz, float), int(ns[0]), {}, _readonly(rel))
