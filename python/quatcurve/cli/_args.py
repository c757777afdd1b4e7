"""Value types for the command line's numeric flags: strict decimal syntax and checked ranges.

Python's ``int``/``float`` accept more than a user means: ``1_5`` is 15, ``' 7 '`` is 7, ``nan``
and ``infinity`` are floats. A flag value here must be a plain decimal number
(``[+-]digits[.digits][e[+-]digits]``; integers without the fraction and exponent), finite and
inside the flag's range, else argparse reports ``argument --flag: ...`` (one line, exit status 2).

>>> integer(1, 10)("7")
7
>>> positive_float()("0.25")
0.25
"""

from __future__ import annotations

import argparse
import re
from typing import Callable, Optional

from ..keyframes import DECIMAL

__all__ = ["integer", "positive_float", "number_list", "MAX_SAMPLES", "MAX_FRAMES", "MAX_TRIALS"]

#: ``eval --samples`` and the number of samples ``eval --dt`` / ``animate --fps`` may give
#: (a 10^6-row CSV is about 250 MB; the arrays behind it about 100 MB).
MAX_SAMPLES = 1_000_000
#: ``animate --frames`` for a GIF (each frame is rendered by matplotlib and kept until written).
MAX_FRAMES = 1_000
#: ``paper --trials``
MAX_TRIALS = 10_000

_INTEGER = re.compile(r"[+-]?[0-9]+")
_MAX_DIGITS = 30  # longer integers are out of every range here; int() would refuse 4300+ anyway


def integer(lo: Optional[int] = None, hi: Optional[int] = None) -> Callable[[str], int]:
    """An argparse ``type=``: a decimal integer ``lo ≤ n ≤ hi`` (bounds optional).

    >>> integer(1, 5)("9")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be at most 5, got 9
    >>> integer(1)("1_5")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: not an integer: '1_5'
    """

    def parse(text: str) -> int:
        if not _INTEGER.fullmatch(text):
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}")
        if len(text.lstrip("+-").lstrip("0")) > _MAX_DIGITS:
            raise argparse.ArgumentTypeError(f"out of range: {text[:20]}... ({len(text)} digits)")
        n = int(text)
        if lo is not None and n < lo:
            raise argparse.ArgumentTypeError(f"must be at least {lo}, got {n}")
        if hi is not None and n > hi:
            raise argparse.ArgumentTypeError(f"must be at most {hi}, got {n}")
        return n

    parse.__name__ = "integer"
    return parse


def _float(text: str) -> float:
    if not DECIMAL.fullmatch(text):
        low = text.strip().lower().lstrip("+-")
        if low in ("nan", "inf", "infinity"):
            raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    x = float(text)
    if x != x or x in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r} (out of the float range)")
    return x


def positive_float(hi: Optional[float] = None) -> Callable[[str], float]:
    """An argparse ``type=``: a finite decimal number ``0 < x ≤ hi``.

    >>> positive_float()("-1")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be positive, got -1.0
    >>> positive_float()("nan")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be finite, got 'nan'
    """

    def parse(text: str) -> float:
        x = _float(text)
        if not x > 0:
            raise argparse.ArgumentTypeError(f"must be positive, got {x!r}")
        if hi is not None and x > hi:
            raise argparse.ArgumentTypeError(f"must be at most {hi:g}, got {x:g}")
        return x

    parse.__name__ = "positive_float"
    return parse


def number_list(text: str) -> list:
    """An argparse ``type=``: comma-separated finite decimal numbers (``--knots``).

    >>> number_list("0, 0,1.5")
    [0.0, 0.0, 1.5]
    >>> number_list("0,1_0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: item 1: not a number: '1_0'
    """
    items = [s.strip() for s in text.split(",")]
    if items and items[-1] == "":
        items.pop()  # a trailing comma
    out = []
    for i, s in enumerate(items):
        try:
            out.append(_float(s))
        except argparse.ArgumentTypeError as e:
            raise argparse.ArgumentTypeError(f"item {i}: {e}") from None
    if not out:
        raise argparse.ArgumentTypeError("empty list")
    return out
