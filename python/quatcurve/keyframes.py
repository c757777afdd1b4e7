"""Reading timed rotations (keyframes or control rotations) from CSV or JSON files.

Columns (CSV header, or JSON object keys; any order, names case-sensitive):

* ``t``: time;
* the rotation, either ``qx, qy, qz, qw`` (quaternion, scalar-last, any non-zero norm) or
  ``rx, ry, rz`` (rotation vector, radians);
* optional ``wx, wy, wz``: body angular velocity (rad/s), used by Hermite ends;
* optional ``x, y, z``: position (rigid-motion keyframes, ``quatcurve animate``).

CSV: one header line, comma-separated numbers, blank lines and lines starting with ``#``
ignored. JSON: a list of objects ``[{"t": 0, "qx": 0, ...}, ...]`` or
``{"keyframes": [ ... ]}``. Every problem raises :class:`KeyframeError` whose message is
``FILE:LINE:COL: message``.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["Keyframes", "KeyframeError", "read_keyframes", "parse_keyframes"]

QUAT_COLUMNS = ("qx", "qy", "qz", "qw")
ROTVEC_COLUMNS = ("rx", "ry", "rz")
OMEGA_COLUMNS = ("wx", "wy", "wz")
XYZ_COLUMNS = ("x", "y", "z")


class KeyframeError(ValueError):
    """A malformed keyframe file; ``str(e)`` is ``FILE:LINE:COL: message``.

    >>> str(KeyframeError("k.csv", 3, 5, "not a number: 'x'"))
    "k.csv:3:5: not a number: 'x'"
    """

    def __init__(self, path: str, line: int, col: int, message: str) -> None:
        super().__init__(f"{path}:{line}:{col}: {message}")
        self.path, self.line, self.col, self.message = path, line, col, message


@dataclass
class Keyframes:
    """Rows read from a file: times ``t`` (n,), scalar-last quaternions ``quats`` (n, 4),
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
    positions: List[Dict[str, Tuple[int, int]]]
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


def _line_col(text: str, index: int) -> Tuple[int, int]:
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


def _number(path: str, line: int, col: int, name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise KeyframeError(path, line, col, f"{name} must be a number, got {json.dumps(value)}")
    try:
        x = float(value)
    except ValueError:
        raise KeyframeError(path, line, col, f"{name} is not a number: {value!r}") from None
    if not np.isfinite(x):
        raise KeyframeError(path, line, col, f"{name} is not finite: {value!r}")
    return x


def _columns(path: str, line: int, col: int, names: Sequence[str]) -> Tuple[str, ...]:
    have = set(names)
    if "t" not in have:
        raise KeyframeError(path, line, col, "missing column 't'")
    if have.issuperset(QUAT_COLUMNS):
        rot = QUAT_COLUMNS
    elif have.issuperset(ROTVEC_COLUMNS):
        rot = ROTVEC_COLUMNS
    else:
        raise KeyframeError(
            path, line, col, "need rotation columns qx,qy,qz,qw (quaternion) or rx,ry,rz (rotation vector)"
        )
    extra = OMEGA_COLUMNS if have.issuperset(OMEGA_COLUMNS) else ()
    xyz = XYZ_COLUMNS if have.issuperset(XYZ_COLUMNS) else ()
    return ("t",) + rot + extra + xyz


def _build(path: str, rows: List[Dict[str, float]], positions: List[Dict[str, Tuple[int, int]]],
           cols: Tuple[str, ...], header: Tuple[int, int]) -> Keyframes:
    if not rows:
        raise KeyframeError(path, header[0], header[1], "no rows")
    t = np.array([r["t"] for r in rows])
    if "qw" in cols:
        quats = np.array([[r[c] for c in QUAT_COLUMNS] for r in rows])
        for i, q in enumerate(quats):
            if not q.any():
                raise KeyframeError(path, *positions[i]["qx"], "zero quaternion")
        quats = quats / np.linalg.norm(quats, axis=1, keepdims=True)
    else:
        quats = Rotation.from_rotvec([[r[c] for c in ROTVEC_COLUMNS] for r in rows]).as_quat()
    omega = np.array([[r[c] for c in OMEGA_COLUMNS] for r in rows]) if "wx" in cols else None
    xyz = np.array([[r[c] for c in XYZ_COLUMNS] for r in rows]) if "x" in cols else None
    return Keyframes(path, t, quats, omega, positions, xyz)


def _parse_csv(text: str, path: str) -> Keyframes:
    rows: List[Dict[str, float]] = []
    positions: List[Dict[str, Tuple[int, int]]] = []
    names: Optional[List[str]] = None
    cols: Tuple[str, ...] = ()
    header = (1, 1)
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields, starts, pos = [], [], 0
        for part in line.split(","):
            lead = len(part) - len(part.lstrip())
            fields.append(part.strip())
            starts.append(pos + lead + 1)
            pos += len(part) + 1
        if names is None:
            names, header = fields, (lineno, 1)
            for f, c in zip(fields, starts):
                if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", f):
                    raise KeyframeError(path, lineno, c, f"bad column name {f!r} in the header")
            cols = _columns(path, lineno, 1, names)
            continue
        if len(fields) != len(names):
            col = starts[len(names)] if len(fields) > len(names) else len(line) + 1
            raise KeyframeError(path, lineno, col, f"expected {len(names)} fields, got {len(fields)}")
        row, where = {}, {}
        for name, f, c in zip(names, fields, starts):
            if name in cols:
                row[name] = _number(path, lineno, c, name, f)
                where[name] = (lineno, c)
        rows.append(row)
        positions.append(where)
    if names is None:
        raise KeyframeError(path, 1, 1, "empty file: expected a header line such as t,qx,qy,qz,qw")
    return _build(path, rows, positions, cols, header)


def _parse_json(text: str, path: str) -> Keyframes:
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise KeyframeError(path, e.lineno, e.colno, e.msg) from None
    start = 0
    if isinstance(doc, dict):
        if "keyframes" not in doc:
            raise KeyframeError(path, 1, 1, "expected a list of keyframes or an object with key 'keyframes'")
        m = re.search(r'"keyframes"\s*:\s*', text)
        start = m.end() if m else 0
        doc = doc["keyframes"]
    if not isinstance(doc, list):
        raise KeyframeError(path, *_line_col(text, start), "keyframes must be a JSON list of objects")
    # Walk the list again to learn where each element starts.
    dec = json.JSONDecoder()
    idx = text.index("[", start) + 1
    ws = re.compile(r"[\s,]*")
    rows: List[Dict[str, float]] = []
    positions: List[Dict[str, Tuple[int, int]]] = []
    cols: Tuple[str, ...] = ()
    for item in doc:
        idx = ws.match(text, idx).end()
        line, col = _line_col(text, idx)
        _, idx = dec.raw_decode(text, idx)
        if not isinstance(item, dict):
            raise KeyframeError(path, line, col, "each keyframe must be a JSON object")
        if not cols:
            cols = _columns(path, line, col, list(item))
        missing = [c for c in cols if c not in item]
        if missing:
            raise KeyframeError(path, line, col, f"missing key {missing[0]!r}")
        rows.append({c: _number(path, line, col, c, item[c]) for c in cols})
        positions.append({c: (line, col) for c in cols})
    return _build(path, rows, positions, cols or ("t",), _line_col(text, start))


def parse_keyframes(text: str, path: str = "<string>", fmt: Optional[str] = None) -> Keyframes:
    """Parses keyframe ``text``; ``fmt`` is ``"csv"`` or ``"json"`` (default: guessed from
    ``path``'s suffix, else from the first character).

    >>> parse_keyframes('[{"t": 0, "rx": 0, "ry": 0, "rz": 0}, {"t": 2, "rx": 1}]', "k.json")
    Traceback (most recent call last):
    ...
    quatcurve.keyframes.KeyframeError: k.json:1:39: missing key 'ry'
    """
    if fmt is None:
        low = path.lower()
        if low.endswith(".json"):
            fmt = "json"
        elif low.endswith(".csv"):
            fmt = "csv"
        else:
            fmt = "json" if text.lstrip()[:1] in ("[", "{") else "csv"
    return _parse_json(text, path) if fmt == "json" else _parse_csv(text, path)


def read_keyframes(path: str, fmt: Optional[str] = None) -> Keyframes:
    """Reads a keyframe file (see the module docstring for the format).

    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "k.csv")
    >>> _ = open(p, "w").write("t,qx,qy,qz,qw\\n0,0,0,0,2\\n1,0,0,1,1\\n")
    >>> read_keyframes(p).quats.round(6)
    array([[0.      , 0.      , 0.      , 1.      ],
           [0.      , 0.      , 0.707107, 0.707107]])
    """
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise KeyframeError(path, 1, 1, f"cannot read: {getattr(e, 'strerror', None) or e}") from None
    return parse_keyframes(text, path, fmt)
