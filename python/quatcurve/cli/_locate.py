"""File positions for the library's errors about keyframe rows.

The library names its arguments and the first offending index (``times[2] <= times[1]``,
``positions[3] is not finite``, ``omega_b ...``); the command line built those arguments from
the rows of a keyframe file, so it can point at ``FILE:LINE:COL`` of the row and column.
"""

from __future__ import annotations

import re
from typing import Optional

from ..keyframes import Keyframes, KeyframeError

__all__ = ["locate"]

# argument name -> column (None: the rotation column); an index [i] selects row i
_COLUMN_OF = {"times": "t", "t": "t", "t0": "t", "rotations": None, "quats": None, "q": None,
              "positions": "x", "points": "x", "velocities": "x", "angular_velocities": "wx",
              "omega": "wx", "rot_a": None, "rot_b": None, "omega_a": "wx", "omega_b": "wx"}
_ROW_OF = {"rot_a": 0, "omega_a": 0, "rot_b": 1, "omega_b": 1, "t0": 0}
_NAMED = re.compile(r"\b(" + "|".join(sorted(_COLUMN_OF, key=len, reverse=True)) + r")\b(?:\[(\d+)\])?")


def locate(kf: Keyframes, message: str, default_row: Optional[int] = None) -> KeyframeError:
    """The :class:`KeyframeError` at the row and column ``message`` names (default: row
    ``default_row``, else the last row, in the rotation column).

    >>> from quatcurve.keyframes import parse_keyframes
    >>> kf = parse_keyframes("t,rx,ry,rz\\n0,0,0,0\\n1,0,0,1\\n1,0,1,0\\n", "k.csv")
    >>> str(locate(kf, "times must be strictly increasing: times[2] <= times[1]"))
    'k.csv:4:1: times must be strictly increasing: times[2] <= times[1]'
    """
    rot = "qx" if "qx" in kf.positions[0] else "rx"
    row = len(kf) - 1 if default_row is None else default_row
    column = rot
    named = list(_NAMED.finditer(message))
    m = next((m for m in named if m.group(2) is not None or m.group(1) in _ROW_OF), named[0] if named else None)
    if m is not None:  # the first argument with an index wins, else the first one named
        name, index = m.group(1), m.group(2)
        row = int(index) if index is not None else _ROW_OF.get(name, row)
        column = _COLUMN_OF[name] or rot
    return kf.error(min(row, len(kf) - 1), column, message)
