"""Runs the docstring examples of every module of the package (each public item has one)."""

import doctest
import importlib
import pkgutil

import pytest

import quatcurve

MODULES = sorted(
    ["quatcurve"]
    + [m.name for m in pkgutil.walk_packages(quatcurve.__path__, "quatcurve.") if not m.name.endswith("_native")]
)


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} doctest failures in {name}"


def test_doctests_exist():
    """Guards against a runner that silently finds nothing."""
    finder = doctest.DocTestFinder()
    total = sum(
        len([t for t in finder.find(importlib.import_module(n)) if t.examples]) for n in MODULES
    )
    assert total >= 20
