"""The doctests of every module of the installed package (so they run whether it is installed or editable)."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import uavsearch

MODULES = sorted(m.name for m in pkgutil.walk_packages(uavsearch.__path__, "uavsearch."))


@pytest.mark.parametrize("name", MODULES)
def test_module_doctests(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} doctests of {name} failed"


def test_the_doctests_are_found():
    finder = doctest.DocTestFinder()
    found = sum(len([t for t in finder.find(importlib.import_module(n)) if t.examples]) for n in MODULES)
    assert found >= 12
