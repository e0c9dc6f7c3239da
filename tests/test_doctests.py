"""Every docstring example in the package runs and prints what it says."""

import doctest
import importlib
import pkgutil

import pytest

import minirotor

_FINDER = doctest.DocTestFinder()


def _modules_with_examples():
    names = []
    for info in pkgutil.walk_packages(minirotor.__path__, prefix="minirotor."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        if any(t.examples for t in _FINDER.find(module)):
            names.append(info.name)
    return ["minirotor", *sorted(names)]


MODULES = _modules_with_examples()


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0, f"{result.failed} doctest failures in {name}"
