"""Output files of the command line: written whole or not at all.

:func:`atomic_output` yields a temporary path in the target's folder (same suffix, so writers
that choose the format by suffix still do); the temporary file is renamed over the target only
when the block finishes, and removed on any error, so an error never leaves a half-written or
stale file. :func:`check_finite` refuses to write non-finite numbers (a library bug if reached).

>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> with atomic_output(os.path.join(d, "a.csv")) as tmp:
...     _ = open(tmp, "w").write("x\\n")
>>> os.listdir(d)
['a.csv']
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from typing import Iterator

import numpy as np

from . import CliError

__all__ = ["atomic_output", "check_folder", "check_finite"]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def check_folder(path: str, flag: str = "--out") -> None:
    """A :class:`CliError` now, before any work, if ``path``'s folder does not exist or
    ``path`` is a folder.

    >>> check_folder("/nonexistent/o.csv")
    Traceback (most recent call last):
    ...
    quatcurve.cli.CliError: --out /nonexistent/o.csv: no such folder: /nonexistent
    """
    if not path:
        raise CliError(f"{flag}: empty path")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise CliError(f"{flag} {path}: no such folder: {folder}")
    if os.path.isdir(path):
        raise CliError(f"{flag} {path}: is a folder")


@contextlib.contextmanager
def atomic_output(path: str, flag: str = "--out") -> Iterator[str]:
    """A temporary path beside ``path``; renamed to ``path`` on success, removed on error.

    The folder must exist (``flag: cannot write PATH: ...`` otherwise, a :class:`CliError`).
    """
    folder = os.path.dirname(os.path.abspath(path))
    base = os.path.basename(path)
    suffix = os.path.splitext(base)[1]
    check_folder(path, flag)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{base}.", suffix=f".tmp{suffix}", dir=folder)
    except OSError as e:
        raise CliError(f"{flag} {path}: cannot write: {e.strerror or e}") from None
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a new file gets the usual mode
        os.replace(tmp, path)
    except OSError as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise CliError(f"{flag} {path}: cannot write: {e.strerror or e}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def check_finite(what: str, *arrays: np.ndarray) -> None:
    """Raises ``RuntimeError`` (an internal error, exit status 1) if any array holds NaN or inf:
    the library must reject what it cannot represent, the command line never writes it.

    >>> check_finite("samples", np.array([[0.0, np.nan]]))
    Traceback (most recent call last):
    ...
    RuntimeError: samples: row 0 is not finite; nothing was written
    """
    for a in arrays:
        a = np.asarray(a, dtype=float)
        bad = ~np.isfinite(a.reshape(len(a), -1)).all(axis=1) if a.ndim else ~np.isfinite(a[None])
        if bad.any():
            raise RuntimeError(f"{what}: row {int(np.argmax(bad))} is not finite; nothing was written")
