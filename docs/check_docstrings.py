"""Validate the docstrings of quatcurve's public API against numpydoc's rules.

Every public name (``__all__`` of the package and of its public modules), and every public
method and property of the public classes, is checked with :func:`numpydoc.validate.validate`.
The checks are the ones ``docs/conf.py`` gives Sphinx (``numpydoc_validation_checks``), so the
site build and this script fail on the same docstrings.

Usage: ``python docs/check_docstrings.py [name-prefix ...]`` prints one line per problem and
exits non-zero when there is any.
"""

from __future__ import annotations

import importlib
import inspect
import sys
from typing import Iterator, List, Tuple

from numpydoc.validate import validate

#: The public modules; their ``__all__`` are the public API (with the package's own).
MODULES = ["quatcurve", "quatcurve.io", "quatcurve.export", "quatcurve.dynamics",
           "quatcurve.baselines", "quatcurve.clip", "quatcurve.motion", "quatcurve.keyframes",
           "quatcurve.plot", "quatcurve.viewer"]

#: numpydoc checks that are not enforced (the rest are): GL01/GL02 (where the text starts and
#: ends relative to the quotes), SA01 (a See Also section everywhere), ES01 (an extended summary
#: everywhere). Shared with docs/conf.py.
EXCLUDED_CHECKS = {"GL01", "GL02", "SA01", "ES01"}

def object_at(path: str):
    """The Python object an import path names (a module, then attributes; class attributes as
    stored, so a property is the property), or None. Shared with docs/conf.py and the site tests."""
    parts = path.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        try:
            for name in parts[i:]:
                obj = inspect.getattr_static(obj, name) if inspect.isclass(obj) else getattr(obj, name)
        except AttributeError:
            return None
        return obj
    return None


def _members(cls: type, path: str) -> Iterator[str]:
    for name, value in vars(cls).items():
        if name.startswith("_") and name not in ("__call__",):
            continue
        if isinstance(value, (staticmethod, classmethod)):
            value = value.__func__
        if callable(value) or isinstance(value, property):
            yield f"{path}.{name}"


def public_names() -> List[str]:
    """Import paths of every public function, class, method and property."""
    seen, names = set(), []
    for mod_name in MODULES:
        mod = importlib.import_module(mod_name)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue  # constants: documented in their module's docstring
            key = id(obj)
            if key in seen:
                continue
            seen.add(key)
            path = f"{mod_name}.{name}"
            names.append(path)
            if inspect.isclass(obj):
                if issubclass(obj, tuple) and hasattr(obj, "_fields"):
                    continue  # NamedTuple: the fields are documented in the class docstring
                names.extend(_members(obj, path))
    return names


def problems(prefixes: Tuple[str, ...] = ()) -> List[str]:
    out = []
    for path in public_names():
        if prefixes and not path.startswith(prefixes):
            continue
        result = validate(path)
        for code, message in result["errors"]:
            if code not in EXCLUDED_CHECKS:
                out.append(f"{path}: {code} {message}")
    return out


if __name__ == "__main__":
    found = problems(tuple(sys.argv[1:]))
    print("\n".join(found))
    print(f"{len(found)} problem(s) in {len(public_names())} public names", file=sys.stderr)
    sys.exit(1 if found else 0)
