"""Reading timed rotations (keyframes or control rotations) from CSV or JSON files.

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
    """A malformed keyframe file; ``str(e)`` is ``FILE:LINE:COL: message`` (``FILE: message``
    when ``line`` is None: the file as a whole).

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
    """Rows read from a file: times ``t`` (n,), scalar-last unit quaternions ``quats`` (n, 4),
    optional body angular velocities ``omega`` (n, 3), and where each row and column came from
    (for error messages: :meth:`where`).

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
    #: optional positions ``(n, 3)`` from columns ``x, y, z``
    xyz: Optional[np.ndarray] = None

    def __len__(self) -> int:
        return len(self.t)

    def rotations(self) -> Rotation:
        """The rows' rotations as one stacked ``Rotation``.

        >>> len(parse_keyframes("t,rx,ry,rz\\n0,0,0,0\\n1,0,0,1\\n").rotations())
        2
        """
        return Rotation.from_quat(self.quats)

    def where(self, row: int, column: str = "t") -> Tuple[str, int, int]:
        """``(path, line, col)`` of ``column`` in row ``row`` (0-based row index).

        >>> parse_keyframes("t,rx,ry,rz\\n0,0,0,0\\n1,0,0,1\\n", "k.csv").where(0, "ry")
        ('k.csv', 2, 5)
        """
        pos = self.positions[min(max(row, 0), len(self.positions) - 1)]
        line, col = pos.get(column, next(iter(pos.values())))
        return self.path, line, col

    def error(self, row: int, column: str, message: str) -> KeyframeError:
        """A :class:`KeyframeError` pointing at ``column`` of row ``row``.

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
    """Parses keyframe ``text``; ``fmt`` is ``"csv"`` or ``"json"`` (default: guessed from
    ``path``'s suffix, else from the first character).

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
    """Reads a keyframe file (see the module docstring for the format).

    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "k.csv")
    >>> _ = open(p, "w").write("t,qx,qy,qz,qw\\n0,0,0,0,2\\n1,0,0,1,1\\n")
    >>> read_keyframes(p).quats.round(6)
    array([[0.      , 0.      , 0.      , 1.      ],
           [0.      , 0.      , 0.707107, 0.707107]])
    """
    path = os.fspath(path)
    return parse_keyframes(_read_text(path), path, fmt)
