"""Reading timed rotations (keyframes or control rotations) from CSV or JSON files.

:func:`read_keyframes` reads a file and :func:`parse_keyframes` a string into
:class:`Keyframes`; the ``quatcurve`` command line and :func:`quatcurve.io.read_trajectory`
(format ``"csv"``/``"json"``) read the same files.

Columns (CSV header, or JSON object keys; any order, names case-sensitive):

* ``t``: time;
* the rotation, either ``qx, qy, qz, qw`` (quaternion, scalar-last, any non-zero norm) or
  ``rx, ry, rz`` (rotation vector, radians);
* optional ``wx, wy, wz``: body angular velocity (rad/s), used by Hermite ends;
* optional ``x, y, z``: position (rigid-motion keyframes, ``quatcurve animate``).

A column group is all or nothing (``wx, wy`` without ``wz`` is an error); other columns are
ignored. Numbers are plain decimals (``-1.5e3``; no ``1_5``, ``nan`` or ``inf``) and finite.

CSV: UTF-8 (a BOM is skipped), LF or CRLF line ends, one header line, comma-separated fields,
blank lines and lines starting with ``#`` ignored. JSON: a list of objects
``[{"t": 0, "qx": 0, ...}, ...]`` or ``{"keyframes": [ ... ]}``; duplicate keys, nesting too deep for
the json module and files over :data:`MAX_FILE_BYTES` are refused (the size before reading). Every problem raises :class:`KeyframeError` (a ``ValueError``) whose message is
``FILE:LINE:COL: message`` naming the column (CSV) or the key path such as ``[3].qx`` (JSON);
``FILE: message`` for the file as a whole (cannot be opened, too large).

Constants: ``DECIMAL`` (the regular expression of a plain decimal number), ``MAX_FILE_BYTES``
(16 MiB, the largest keyframe file read, about 600,000 short rows), ``MAX_JSON_DEPTH`` (64,
the deepest JSON nesting reported as such).

>>> from quatcurve.keyframes import parse_keyframes
>>> k = parse_keyframes("t,qx,qy,qz,qw,wx,wy,wz\\n0,0,0,0,2,0,0,0\\n1,0,0,1,1,0,0,1.5\\n", "k.csv")
>>> k.quats.round(6).tolist(), k.omega[1].tolist()     # normalised; body rates (rad/s)
([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.707107, 0.707107]], [0.0, 0.0, 1.5])
>>> parse_keyframes("t,qx,qy,qz\\n0,0,0,0\\n", "k.csv")
Traceback (most recent call last):
...
quatcurve.keyframes.KeyframeError: k.csv:1:1: incomplete columns qx,qy,qz,qw: missing 'qw'
"""

from __future__ import annotations

import bisect
import json
import math
import os
import re
import stat
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["Keyframes", "KeyframeError", "read_keyframes", "parse_keyframes", "DECIMAL",
           "MAX_FILE_BYTES", "MAX_JSON_DEPTH"]

QUAT_COLUMNS = ("qx", "qy", "qz", "qw")
ROTVEC_COLUMNS = ("rx", "ry", "rz")
OMEGA_COLUMNS = ("wx", "wy", "wz")
XYZ_COLUMNS = ("x", "y", "z")
GROUPS = (QUAT_COLUMNS, ROTVEC_COLUMNS, OMEGA_COLUMNS, XYZ_COLUMNS)

#: A plain decimal number: sign, digits with an optional point, optional exponent.
DECIMAL = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
#: Keyframe files larger than this (bytes) are refused before they are read into memory (16 MiB
#: is about 600,000 short rows; reading costs about 1.4 kB of Python objects per row at peak).
MAX_FILE_BYTES = 16 * 2**20
#: JSON nesting too deep for the json module is reported at the first bracket this deep (a
#: keyframe file needs 3 levels: object, list, objects; anything nested in a value is an error).
MAX_JSON_DEPTH = 64

Position = Tuple[int, int]


class KeyframeError(ValueError):
    """A malformed keyframe or trajectory file, with the position of the problem.

    A ``ValueError``; ``str(e)`` is ``FILE:LINE:COL: message``, or ``FILE: message`` when
    `line` is ``None`` (the file as a whole). The parts are kept as the attributes ``path``,
    ``line``, ``col`` and ``message``.

    Parameters
    ----------
    path : str
        The file.
    line : int or None
        The 1-based line, or ``None`` for the file as a whole.
    col : int or None
        The 1-based column (characters), or ``None`` with `line`.
    message : str
        What is wrong.

    Examples
    --------
    >>> from quatcurve.keyframes import KeyframeError
    >>> str(KeyframeError("k.csv", 3, 5, "not a number: 'x'"))
    "k.csv:3:5: not a number: 'x'"
    >>> str(KeyframeError("k.csv", None, None, "cannot read: No such file or directory"))
    'k.csv: cannot read: No such file or directory'
    """

    def __init__(self, path: str, line: Optional[int], col: Optional[int], message: str) -> None:
        where = path if line is None else f"{path}:{line}:{col}"
        super().__init__(f"{where}: {message}")
        self.path, self.line, self.col, self.message = path, line, col, message


@dataclass
class Keyframes:
    """The rows of a keyframe file, and where each value came from.

    A dataclass, as :func:`read_keyframes` and :func:`parse_keyframes` return it; ``len(k)``
    is the number of rows.

    Parameters
    ----------
    path : str
        The file's name (for messages).
    t : ndarray, shape (n,)
        Times, as the file gives them (not checked for order).
    quats : ndarray, shape (n, 4)
        Unit quaternions, scalar-last (normalised from ``qx,qy,qz,qw``, or converted from the
        rotation vectors ``rx,ry,rz``).
    omega : ndarray, shape (n, 3) or None
        Body angular velocities ``wx,wy,wz`` (rad/s), when the file has them.
    positions : list of dict
        Per row, the ``(line, col)`` of each column used (for messages: :meth:`where`).
    xyz : ndarray, shape (n, 3) or None, optional
        Positions ``x,y,z``, when the file has them.

    See Also
    --------
    quatcurve.io.read_trajectory : Exact absolute stamps and more formats.

    Examples
    --------
    >>> from quatcurve.keyframes import parse_keyframes
    >>> k = parse_keyframes("t,rx,ry,rz\\n0,0,0,0\\n1,0,0,1.5\\n", "k.csv")
    >>> k.t, k.rotations()[1].as_rotvec().round(12)
    (array([0., 1.]), array([0. , 0. , 1.5]))
    >>> k.where(1, "rz")
    ('k.csv', 3, 7)
    """

    path: str
    t: np.ndarray
    quats: np.ndarray
    omega: Optional[np.ndarray]
    positions: List[Dict[str, Position]]
    # optional positions (n, 3) from columns x, y, z (documented in the class docstring)
    xyz: Optional[np.ndarray] = None

    def __len__(self) -> int:
        return len(self.t)

    def rotations(self) -> Rotation:
        """The rows' rotations as one ``Rotation``.

        Returns
        -------
        scipy.spatial.transform.Rotation
            The n rotations of `quats`.

        Examples
        --------
        >>> from quatcurve.keyframes import parse_keyframes
        >>> parse_keyframes("t,rx,ry,rz\\n0,0,0,0\\n1,0,0,1\\n").rotations().magnitude().tolist()
        [0.0, 1.0]
        """
        return Rotation.from_quat(self.quats)

    def where(self, row: int, column: str = "t") -> Tuple[str, int, int]:
        """Where a value of the file is: its file, line and column.

        Parameters
        ----------
        row : int
            The row (0-based; clamped to the rows present).
        column : str, optional
            The column name (default ``"t"``; a column not used gives the row's first one).

        Returns
        -------
        tuple of (str, int, int)
            ``(path, line, col)``, 1-based.

        Examples
        --------
        >>> from quatcurve.keyframes import parse_keyframes
        >>> parse_keyframes("t,rx,ry,rz\\n0,0,0,0\\n1,0,0,1\\n", "k.csv").where(0, "ry")
        ('k.csv', 2, 5)
        """
        pos = self.positions[min(max(row, 0), len(self.positions) - 1)]
        line, col = pos.get(column, next(iter(pos.values())))
        return self.path, line, col

    def error(self, row: int, column: str, message: str) -> KeyframeError:
        """Make a :class:`KeyframeError` pointing at a value of the file.

        For checks of your own on the values read (the error is returned, not raised).

        Parameters
        ----------
        row : int
            The row (0-based).
        column : str
            The column name.
        message : str
            What is wrong.

        Returns
        -------
        KeyframeError
            With the position of ``(row, column)``.

        Examples
        --------
        >>> from quatcurve.keyframes import parse_keyframes
        >>> str(parse_keyframes("t,rx,ry,rz\\n0,0,0,0\\n", "k.csv").error(0, "t", "too early"))
        'k.csv:2:1: too early'
        """
        return KeyframeError(*self.where(row, column), message)


def _number(path: str, pos: Position, name: str, value: Any, raw: Optional[str] = None) -> float:
    """``value`` (a CSV field or a JSON value, ``raw`` its JSON text) as a finite float; errors
    name ``name``."""
    if isinstance(value, float):
        x = value
    elif isinstance(value, str) and DECIMAL.fullmatch(value):
        x = float(value)
    elif isinstance(value, str):
        if value.strip().lower().lstrip("+-") in ("nan", "inf", "infinity"):
            raise KeyframeError(path, *pos, f"{name} is not finite: {value!r}")
        raise KeyframeError(path, *pos, f"{name} is not a number: {value[:40]!r}")
    else:  # bool, None, list, dict (JSON ints arrive as floats)
        shown = json.dumps(value) if raw is None else raw
        shown = shown if len(shown) <= 40 else shown[:37] + "..."
        raise KeyframeError(path, *pos, f"{name} must be a number, got {shown}")
    if not math.isfinite(x):
        raise KeyframeError(path, *pos, f"{name} is not finite: {value!r} (out of the float range or NaN)")
    return x


def _columns(path: str, pos: Position, names: Sequence[str], what: str = "column") -> Tuple[str, ...]:
    """The columns used, from the header ``names``: ``t``, one rotation group, optional groups."""
    have = set(names)
    if "t" not in have:
        raise KeyframeError(path, *pos, f"missing {what} 't'")
    for group in GROUPS:
        present = [c for c in group if c in have]
        if present and len(present) < len(group):
            missing = next(c for c in group if c not in have)
            raise KeyframeError(path, *pos, f"incomplete {what}s {','.join(group)}: missing {missing!r}")
    if have.issuperset(QUAT_COLUMNS):
        rot = QUAT_COLUMNS
    elif have.issuperset(ROTVEC_COLUMNS):
        rot = ROTVEC_COLUMNS
    else:
        raise KeyframeError(path, *pos, f"need rotation {what}s qx,qy,qz,qw (quaternion) or rx,ry,rz (rotation vector)")
    extra = OMEGA_COLUMNS if have.issuperset(OMEGA_COLUMNS) else ()
    xyz = XYZ_COLUMNS if have.issuperset(XYZ_COLUMNS) else ()
    return ("t",) + rot + extra + xyz


def _unit_quats(path: str, rows: List[Dict[str, float]], positions: List[Dict[str, Position]],
                cols: Tuple[str, ...]) -> np.ndarray:
    """Scalar-last unit quaternions of the rows (norms from 1e-320 to 1e308 are fine)."""
    if "qw" in cols:
        quats = np.array([[r[c] for c in QUAT_COLUMNS] for r in rows])
        scale = np.abs(quats).max(axis=1)
        zero = np.nonzero(scale == 0)[0]
        if zero.size:
            raise KeyframeError(path, *positions[int(zero[0])]["qx"], "zero quaternion qx,qy,qz,qw")
        quats = quats / scale[:, None]  # max |component| = 1: the norm below neither overflows nor underflows
        return quats / np.linalg.norm(quats, axis=1, keepdims=True)
    rotvec = np.array([[r[c] for c in ROTVEC_COLUMNS] for r in rows])
    with np.errstate(all="ignore"):
        quats = Rotation.from_rotvec(rotvec).as_quat() if len(rotvec) else np.zeros((0, 4))
    bad = np.nonzero(~np.isfinite(quats).all(axis=1))[0]
    if bad.size:
        raise KeyframeError(path, *positions[int(bad[0])]["rx"], "rotation vector rx,ry,rz is too large to convert to a quaternion")
    return quats


def _build(path: str, rows: List[Dict[str, float]], positions: List[Dict[str, Position]],
           cols: Tuple[str, ...], header: Position) -> Keyframes:
    if not rows:
        raise KeyframeError(path, *header, "no rows")
    t = np.array([r["t"] for r in rows])
    quats = _unit_quats(path, rows, positions, cols)
    omega = np.array([[r[c] for c in OMEGA_COLUMNS] for r in rows]) if "wx" in cols else None
    xyz = np.array([[r[c] for c in XYZ_COLUMNS] for r in rows]) if "x" in cols else None
    return Keyframes(path, t, quats, omega, positions, xyz)


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _parse_csv(text: str, path: str) -> Keyframes:
    rows: List[Dict[str, float]] = []
    positions: List[Dict[str, Position]] = []
    names: Optional[List[str]] = None
    cols: Tuple[str, ...] = ()
    header = (1, 1)
    for lineno, line in enumerate(text.split("\n"), start=1):
        if line.endswith("\r"):
            line = line[:-1]
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        parts = line.split(",")
        fields = [p.strip() for p in parts]
        starts, pos = [], 1
        for part in parts:  # 1-based column of each field's first non-blank character
            starts.append(pos + len(part) - len(part.lstrip()))
            pos += len(part) + 1
        if names is None:
            names, header = fields, (lineno, 1)
            seen = set()
            for f, c in zip(fields, starts):
                if not _NAME.fullmatch(f):
                    raise KeyframeError(path, lineno, c, f"bad column name {f[:40]!r} in the header")
                if f in seen:
                    raise KeyframeError(path, lineno, c, f"duplicate column {f!r} in the header")
                seen.add(f)
            cols = _columns(path, header, names)
            used = [(j, name) for j, name in enumerate(names) if name in cols]
            continue
        if len(fields) != len(names):
            col = starts[len(names)] if len(fields) > len(names) else len(line) + 1
            raise KeyframeError(path, lineno, col,
                                f"expected {len(names)} fields ({','.join(names)}), got {len(fields)}")
        where = {name: (lineno, starts[j]) for j, name in used}
        rows.append({name: _number(path, where[name], name, fields[j]) for j, name in used})
        positions.append(where)
    if names is None:
        raise KeyframeError(path, 1, 1, "empty file: expected a header line such as t,qx,qy,qz,qw")
    return _build(path, rows, positions, cols, header)


class _Lines:
    """``(line, col)`` (1-based, columns in characters) of an index into ``text``."""

    def __init__(self, text: str) -> None:
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def __call__(self, index: int) -> Position:
        line = bisect.bisect_right(self.starts, index)
        return line, index - self.starts[line - 1] + 1


_WS = re.compile(r"[ \t\n\r]*")
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')
_DECODER = json.JSONDecoder(parse_int=float)  # ints as floats: a 5000-digit int is inf, not an error


def _too_deep(text: str) -> int:
    """Index of the first bracket nested deeper than MAX_JSON_DEPTH (strings skipped), or -1."""
    depth = 0
    for m in _TOKEN.finditer(text):
        c = m.group()
        if c in "[{":
            depth += 1
            if depth > MAX_JSON_DEPTH:
                return m.start()
        elif c in "]}":
            depth -= 1
    return -1


def _members(text: str, i: int, path: str, lines: _Lines, name: str) -> Tuple[Dict[str, Tuple[Any, int, int]], int]:
    """The members of the JSON object at ``text[i] == '{'`` (already known to be valid JSON):
    ``{key: (value, start, end of the value's text)}`` and the index after ``}``; duplicate keys
    are errors."""
    out: Dict[str, Tuple[Any, int, int]] = {}
    i = _WS.match(text, i + 1).end()
    if text[i] == "}":
        return out, i + 1
    while True:
        key_at = i
        key, i = json.decoder.scanstring(text, i + 1)
        i = _WS.match(text, i).end() + 1  # ':'
        i = _WS.match(text, i).end()
        value, end = _DECODER.raw_decode(text, i)
        if key in out:
            raise KeyframeError(path, *lines(key_at), f"{name}: duplicate key {key!r}")
        out[key] = (value, i, end)
        i = _WS.match(text, end).end()
        if text[i] == "}":
            return out, i + 1
        i = _WS.match(text, i + 1).end()  # after ','


def _parse_json(text: str, path: str) -> Keyframes:
    lines = _Lines(text)
    try:
        _DECODER.decode(text)  # syntax, with the json module's positions
    except json.JSONDecodeError as e:
        raise KeyframeError(path, e.lineno, e.colno, e.msg) from None
    except RecursionError:  # the text before the deep point parsed, so its strings are closed
        deep = _too_deep(text)
        raise KeyframeError(path, *(lines(deep) if deep >= 0 else (1, 1)),
                            f"JSON nested too deeply (a keyframe file needs 3 levels; refused beyond "
                            f"{MAX_JSON_DEPTH})") from None
    i = _WS.match(text).end()
    prefix = ""
    if text[i] == "{":
        top, _ = _members(text, i, path, lines, "the top-level object")
        if "keyframes" not in top:
            raise KeyframeError(path, *lines(i), "expected a list of keyframes or an object with key 'keyframes'")
        i, prefix = top["keyframes"][1], "keyframes"
    if text[i] != "[":
        raise KeyframeError(path, *lines(i), f"{prefix or 'the document'} must be a JSON list of keyframe objects")
    header = lines(i)
    rows: List[Dict[str, float]] = []
    positions: List[Dict[str, Position]] = []
    cols: Tuple[str, ...] = ()
    i = _WS.match(text, i + 1).end()
    k = 0
    while text[i] != "]":
        name = f"{prefix}[{k}]"
        at = lines(i)
        if text[i] != "{":
            raise KeyframeError(path, *at, f"{name}: each keyframe must be a JSON object")
        members, i = _members(text, i, path, lines, name)
        if not cols:
            cols = _columns(path, at, list(members), what="key")
        missing = [c for c in cols if c not in members]
        if missing:
            raise KeyframeError(path, *at, f"{name}: missing key {missing[0]!r}")
        where = {c: lines(members[c][1]) for c in cols}
        rows.append({c: _number(path, where[c], f"{name}.{c}", members[c][0], text[members[c][1]:members[c][2]])
                     for c in cols})
        positions.append(where)
        k += 1
        i = _WS.match(text, i).end()
        if text[i] == ",":
            i = _WS.match(text, i + 1).end()
    return _build(path, rows, positions, cols or ("t",), header)


def parse_keyframes(text: str, path: str = "<string>", fmt: Optional[str] = None) -> Keyframes:
    """Parse keyframes from a string of CSV or JSON text.

    The format is described in :mod:`quatcurve.keyframes`; a leading byte-order mark is
    skipped.

    Parameters
    ----------
    text : str
        The file's text.
    path : str, optional
        The name used in messages (default ``"<string>"``); its suffix chooses the format.
    fmt : {"csv", "json"}, optional
        The format; default by `path`'s suffix (``.csv``, ``.json``), else ``"json"`` when the
        text starts with ``[`` or ``{`` and ``"csv"`` otherwise.

    Returns
    -------
    Keyframes
        The rows, with the position of every value.

    Raises
    ------
    KeyframeError
        A ``ValueError`` whose message is ``PATH:LINE:COL: message`` if the text is malformed:
        a missing, duplicate or incomplete column group (or JSON key), a bad column name, a row
        of the wrong length, a field that is not a finite plain decimal, a zero quaternion,
        invalid or too deeply nested JSON, or no rows.

    See Also
    --------
    read_keyframes : From a file.

    Examples
    --------
    >>> from quatcurve.keyframes import parse_keyframes
    >>> parse_keyframes('[{"t": 0, "rx": 0, "ry": 0, "rz": 0}, {"t": 2, "rx": 0, "ry": 0, "rz": 1}]').t
    array([0., 2.])
    >>> parse_keyframes('[{"t": 0, "rx": 0, "ry": 0, "rz": 0}, {"t": 2, "rx": 1}]', "k.json")
    Traceback (most recent call last):
    ...
    quatcurve.keyframes.KeyframeError: k.json:1:39: [1]: missing key 'ry'
    """
    if text.startswith("\ufeff"):
        text = text[1:]
    if fmt is None:
        low = path.lower()
        if low.endswith(".json"):
            fmt = "json"
        elif low.endswith(".csv"):
            fmt = "csv"
        else:
            fmt = "json" if text.lstrip()[:1] in ("[", "{") else "csv"
    if fmt == "json":
        if not text.strip():
            raise KeyframeError(path, 1, 1, "empty file: expected a JSON list of keyframes")
        return _parse_json(text, path)
    return _parse_csv(text, path)


def _read_text(path: str, max_bytes: Optional[int] = None, kind: str = "keyframe") -> str:
    """The file's text (UTF-8, BOM dropped); refuses files over ``max_bytes`` (default
    :data:`MAX_FILE_BYTES`) before reading."""
    if max_bytes is None:
        max_bytes = MAX_FILE_BYTES
    limit = f"the limit for {kind} files is {max_bytes // 2**20} MiB"
    try:
        with open(path, "rb") as f:
            st = os.fstat(f.fileno())
            if stat.S_ISDIR(st.st_mode):
                raise KeyframeError(path, None, None, "cannot read: is a directory")
            if stat.S_ISREG(st.st_mode) and st.st_size > max_bytes:
                raise KeyframeError(path, None, None, f"file too large ({st.st_size} bytes); {limit}")
            data = f.read(max_bytes + 1)
    except (OSError, ValueError) as e:  # ValueError: a NUL in the path
        if isinstance(e, KeyframeError):
            raise
        raise KeyframeError(path, None, None, f"cannot read: {getattr(e, 'strerror', None) or e}") from None
    if len(data) > max_bytes:
        raise KeyframeError(path, None, None, f"more than {max_bytes} bytes; {limit}")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        col = len(data[data.rfind(b"\n", 0, e.start) + 1:e.start].decode("utf-8", "replace")) + 1
        raise KeyframeError(path, line, col, f"not UTF-8 text: byte 0x{data[e.start]:02x}") from None


def read_keyframes(path: str, fmt: Optional[str] = None) -> Keyframes:
    """Read a keyframe file (CSV or JSON).

    The format is described in :mod:`quatcurve.keyframes`. Files larger than
    ``MAX_FILE_BYTES`` (16 MiB) are refused before they are read; the text must be UTF-8.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    fmt : {"csv", "json"}, optional
        The format; default by the suffix, else by the first character.

    Returns
    -------
    Keyframes
        The rows, with the position of every value.

    Raises
    ------
    KeyframeError
        A ``ValueError`` whose message is ``FILE:LINE:COL: message`` for a malformed file (see
        :func:`parse_keyframes`), or ``FILE: message`` if it cannot be read, is a directory or
        is too large.

    See Also
    --------
    quatcurve.io.read_trajectory : Trajectory files (TUM, EuRoC too) with exact stamps.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.keyframes import read_keyframes
    >>> tmp = tempfile.TemporaryDirectory()
    >>> p = os.path.join(tmp.name, "k.csv")
    >>> _ = open(p, "w").write("t,qx,qy,qz,qw\\n0,0,0,0,2\\n1,0,0,1,1\\n")
    >>> read_keyframes(p).quats.round(6)      # normalised
    array([[0.      , 0.      , 0.      , 1.      ],
           [0.      , 0.      , 0.707107, 0.707107]])
    >>> tmp.cleanup()
    """
    path = os.fspath(path)
    return parse_keyframes(_read_text(path), path, fmt)
