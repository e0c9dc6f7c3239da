"""Layer packages whose names import their modules on first use (PEP 562).

``minirotor.flight`` and ``minirotor.ident`` export tens of names from tens of modules; importing them
all at once pulled scipy.linalg (through the simulator and the model) and every fit module into a
``minirotor frequency`` run that uses none of them: 0.3–0.5 s of a 1.5 s command on a 2-core machine.
With :func:`lazy_namespace` a name is imported when it is first looked up (``from minirotor.flight
import read_csv`` imports ``minirotor.flight.io`` alone), and a submodule is imported by its name
(``minirotor.ident.spectra``), as it was when the package imported everything.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_namespace"]


def lazy_namespace(package: str, origins: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` of ``package``: each name of ``origins`` from its module (``{name: module}``).

    A name that is also the name of one of the package's modules (``composite``, ``verify``) must be
    imported by the package itself: the import of that module binds the module to the name first.
    """
    module = sys.modules[package]

    def __getattr__(name: str) -> Any:
        origin = origins.get(name)
        if origin is not None:
            value = getattr(importlib.import_module(f".{origin}", package), name)
        elif not name.startswith("_") and importlib.util.find_spec(f"{package}.{name}") is not None:
            value = importlib.import_module(f".{name}", package)  # a submodule, as an attribute
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        setattr(module, name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(module)) | set(origins))

    return __getattr__, __dir__
