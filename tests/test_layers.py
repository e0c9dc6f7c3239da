"""Imports go one way: model → flight → ident / qualities / scaling → plotting → report → cli.

Every import counts, at module level and inside functions (the AST of each module is walked whole);
only ``if TYPE_CHECKING:`` blocks are skipped, they import nothing at run time.  Three checks:

* layer order: a module imports only its own or lower layers, except the lazy ``.plot()`` methods
  of results listed in ``LAZY_PLOT`` (docs/architecture.md: a result may draw itself);
* inside the library (every layer below ``cli``) an import inside a function is an explicit
  exception: a lazy ``.plot()``, an optional or slow third-party package (``LAZY_PACKAGES``), or an
  entry of ``LAZY_MODULES`` with its reason; the verbs of ``cli`` import lazily on purpose (the parser
  imports every verb module, so ``minirotor --help`` must not import matplotlib, minirotor.plotting
  or minirotor.report: checked below);
* no import cycle between modules, at module or function level (a graph over modules, not only the
  layer order), except the edges of ``TEMPORARY_CYCLES``.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "minirotor"
RANK = {"errors": 0, "units": 0, "constants": 0, "_typing": 0, "_json": 0, "_table": 0, "_toml": 0, "_version": 0,
        "_threads": 0, "_lazy": 0,
        "_files": 0, "model": 1, "flight": 2, "ident": 3, "qualities": 3, "scaling": 3, "control": 3.5, "fleets": 3.75,
        "plotting": 4, "report": 5,
        "cli": 6, "__init__": 7, "__main__": 7}
MODULES = sorted(p for p in SRC.rglob("*.py"))

# A result draws itself: ``.plot()`` imports its plotting function when called (an upward import by
# design).  (importing module, function, imported module).
LAZY_PLOT = {
    ("ident/response.py", "plot", "plotting/bode.py"),
    ("ident/results.py", "plot", "plotting/fit.py"),
    ("ident/tfresult.py", "plot", "plotting/bode.py"),
    ("ident/verify.py", "plot", "plotting/fit.py"),
}

# Third-party packages imported when first needed: optional dependencies (pyulog, pymavlink,
# pyarrow, pandas: the ``logs`` and ``parquet`` extras; distributed, dask: the ``fleet`` extra) and
# python-control (a core dependency whose import takes about a second, needed only by
# ``to_control()``-like conversions).
LAZY_PACKAGES = {"pyulog", "pymavlink", "pyarrow", "pandas", "control", "distributed", "dask"}
# scipy.signal and scipy.interpolate (0.8 s of CPU to import, a third of a `minirotor frequency` run):
# imported by the functions that resample, filter gusts or chirp-z transform, not by every command
# and scipy.optimize (0.4 s), loaded by the first fit
# and scipy.stats (it imports all three)
# and scipy.linalg where minirotor._threads cannot find scipy's BLAS library to load it alone
LAZY_SUBPACKAGES = {"scipy.signal", "scipy.interpolate", "scipy.optimize", "scipy.stats", "scipy.linalg"}

# Imports of minirotor modules inside library functions, each with its reason.
LAZY_MODULES: dict[tuple[str, str], str] = {
    ("flight/record.py", "flight/resample.py"): "FlightRecord.from_dataframe(resample=) puts jittered columns through "
                                                "resample(), which builds FlightRecords (issue 21)",
    ("fleets/engine.py", "control/__init__.py"): "an entry's design (issue 22) only when the manifest asks for one: "
                                                 "control adds 0.2 s to every worker's start otherwise",
    ("fleets/engine.py", "control/plant.py"): "the same design_row",
    ("fleets/engine.py", "control/spec.py"): "the same design_row",
    ("fleets/manifest.py", "control/plant.py"): "a manifest's mixer gain checked by the design's own rule, only when "
                                                "an entry asks for a design",
    ("fleets/manifest.py", "control/spec.py"): "a manifest's design spec read before any work, only when given",
}

# Known cycles left out of the cycle check, as edges (importer, imported): none.
TEMPORARY_CYCLES: dict[tuple[str, str], str] = {
    ("flight/record.py", "flight/resample.py"): "from_dataframe(resample=), imported when called (LAZY_MODULES)",
}
# Imports of minirotor modules kept inside functions on purpose, each with its reason.
TEMPORARY_LAZY: dict[tuple[str, str], str] = {
    ("flight/readers.py", "flight/io.py"): "the dispatcher loads a format's reader only for a file of it",
    ("flight/readers.py", "flight/ulog.py"): "pyulog is optional: loaded only for a .ulg file",
    ("flight/readers.py", "flight/dataflash.py"): "pymavlink is optional: loaded only for a .bin file",
    ("flight/readers.py", "flight/systemid.py"): "SystemID tests exist only in DataFlash logs",
    ("flight/readers.py", "flight/normalise.py"): "the dispatcher loads a format's reader only for a file of it",
}


@dataclass(frozen=True)
class Import:
    source: str  # importing module, relative to src/minirotor ("ident/fit.py")
    target: tuple[str, ...]  # dotted name of the imported module ("minirotor", "ident", "fit")
    lazy: bool  # inside a function
    function: str | None  # the outermost enclosing function
    line: int


def _rel(path: Path) -> str:
    return path.relative_to(SRC).as_posix()


def _layer(parts: list[str] | tuple[str, ...]) -> str:
    return parts[0].removesuffix(".py") if parts else "__init__"


def _module_file(target: tuple[str, ...]) -> str | None:
    """The file of a minirotor module ``("minirotor", "ident", "fit")`` → ``"ident/fit.py"``."""
    parts = target[1:]
    if not parts:
        return "__init__.py"
    base = SRC.joinpath(*parts)
    if base.with_suffix(".py").is_file():
        return "/".join(parts) + ".py"
    if (base / "__init__.py").is_file():
        return "/".join(parts) + "/__init__.py"
    return None


def _imports_of(path: Path, source: str | None = None) -> Iterator[Import]:
    """Every run-time import of a module: module level and inside functions, not under TYPE_CHECKING."""
    rel = _rel(path)
    package = ["minirotor", *path.relative_to(SRC).parts[:-1]]
    source = path.read_text() if source is None else source

    def targets(node: ast.Import | ast.ImportFrom) -> Iterator[tuple[str, ...]]:
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield tuple(alias.name.split("."))
            return
        if node.level:
            base = package[: len(package) - node.level + 1]
            module = (*base, *(node.module.split(".") if node.module else []))
        else:
            module = tuple(node.module.split("."))  # type: ignore[union-attr]
        if module[0] != "minirotor":
            yield module
            return
        for alias in node.names:  # ``from pkg import submodule`` imports the submodule
            sub = (*module, alias.name)
            yield sub if _module_file(sub) and not _is_init_name(module, alias.name) else module

    def walk(node: ast.AST, function: str | None) -> Iterator[Import]:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                yield from (i for c in child.orelse for i in walk_one(c, function))
                continue
            yield from walk_one(child, function)

    def walk_one(node: ast.AST, function: str | None) -> Iterator[Import]:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            for target in dict.fromkeys(targets(node)):
                yield Import(rel, target, function is not None, function, node.lineno)
            return
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and function is None:
            yield from walk(node, node.name)
            return
        yield from walk(node, function)

    yield from walk(ast.parse(source), None)


def _is_init_name(module: tuple[str, ...], name: str) -> bool:
    """``from minirotor import __version__``: a name of the package, not a submodule."""
    return name.startswith("__")


ALL_IMPORTS = [i for p in MODULES for i in _imports_of(p)]


def _internal(i: Import) -> str | None:
    return _module_file(i.target) if i.target[0] == "minirotor" else None


@pytest.mark.parametrize("path", MODULES, ids=_rel)
def test_module_imports_only_lower_or_same_layers(path):
    rel = _rel(path)
    own = _layer(path.relative_to(SRC).parts)
    for i in (i for i in ALL_IMPORTS if i.source == rel):
        if i.target[0] != "minirotor":
            if own not in ("plotting", "cli", "__init__", "__main__"):
                assert i.target[0] != "matplotlib", f"{rel}:{i.line} imports matplotlib outside minirotor.plotting"
            continue
        target = _internal(i)
        assert target is not None, f"{rel}:{i.line} imports {'.'.join(i.target)}, which does not exist"
        layer = _layer(target.split("/"))
        if (rel, i.function, target) in LAZY_PLOT:
            continue
        assert RANK[layer] <= RANK[own], (
            f"{rel}:{i.line} imports {'.'.join(i.target)} (layer {layer} above {own})"
            + (f" inside {i.function}()" if i.lazy else ""))


def test_library_imports_inside_functions_are_listed():
    """Below ``cli`` an import inside a function is a listed exception, not a way around a cycle."""
    unlisted = []
    for i in ALL_IMPORTS:
        if not i.lazy or _layer(i.source.split("/")) in ("cli", "__init__", "__main__"):
            continue
        if i.target[0] != "minirotor":
            if i.target[0] in LAZY_PACKAGES or ".".join(i.target[:2]) in LAZY_SUBPACKAGES or (
                    i.target[0] == "matplotlib" and i.source.startswith("plotting/")):
                continue
            unlisted.append(f"{i.source}:{i.line} imports {'.'.join(i.target)} inside {i.function}()")
            continue
        target = _internal(i)
        if (i.source, i.function, target) in LAZY_PLOT or (i.source, target) in LAZY_MODULES:
            continue
        if (i.source, target) in TEMPORARY_LAZY:
            continue
        unlisted.append(f"{i.source}:{i.line} imports {'.'.join(i.target)} inside {i.function}()")
    assert not unlisted, "imports inside library functions that no list explains:\n" + "\n".join(unlisted)


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {_rel(p): set() for p in MODULES}
    for i in ALL_IMPORTS:
        target = _internal(i)
        if target is None or target == i.source:
            continue
        if (i.source, i.function, target) in LAZY_PLOT or (i.source, target) in TEMPORARY_CYCLES:
            continue
        graph[i.source].add(target)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle per strongly connected component of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    cycles = []
    for component in components:  # a shortest path back to the start, for the message
        members = set(component)
        start = component[0]
        paths = {start: [start]}
        frontier = [start]
        found = None
        while frontier and found is None:
            nxt = []
            for v in frontier:
                for w in sorted(graph[v] & members):
                    if w == start:
                        found = paths[v] + [start]
                        break
                    if w not in paths:
                        paths[w] = paths[v] + [w]
                        nxt.append(w)
                if found:
                    break
            frontier = nxt
        cycles.append(found or component)
    return cycles


def test_no_import_cycles():
    cycles = _cycles(_graph())
    assert not cycles, "import cycles:\n" + "\n".join(" -> ".join(c) for c in cycles)


def test_cycle_finder_finds_a_function_level_cycle():
    """The checker itself: a cycle closed by an import inside a function is found, a chain is not."""
    assert _cycles({"a.py": {"b.py"}, "b.py": {"a.py"}, "c.py": set()}) == [["a.py", "b.py", "a.py"]]
    assert _cycles({"a.py": {"b.py"}, "b.py": {"c.py"}, "c.py": set()}) == []
    text = ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .vehicle import VehicleReport\n"
            "class A:\n    def draw(self):\n        if True:\n            from ..plotting import fit\n"
            "def f():\n    def g():\n        import numpy\n")
    found = {(i.target, i.lazy, i.function) for i in _imports_of(SRC / "report" / "x.py", text)}
    assert found == {(("typing",), False, None), (("minirotor", "plotting", "fit"), True, "draw"),
                     (("numpy",), True, "f")}  # nested imports seen, TYPE_CHECKING skipped


def test_allow_lists_name_real_imports():
    """Every allow-list entry still matches an import: a stale entry would hide a future one."""
    seen = {(i.source, _internal(i)) for i in ALL_IMPORTS}
    seen_plot = {(i.source, i.function, _internal(i)) for i in ALL_IMPORTS}
    stale = [e for e in LAZY_PLOT if e not in seen_plot]
    stale += [e for e in (*LAZY_MODULES, *TEMPORARY_CYCLES, *TEMPORARY_LAZY) if e not in seen]
    assert not stale, f"allow-list entries that match no import: {stale}"


MAX_LINES = 500
ARCHITECTURE = SRC.parents[1] / "docs" / "architecture.md"


def test_modules_stay_under_500_lines_or_are_named_with_a_reason():
    """A module over 500 lines is named in docs/architecture.md's list of exceptions, with its reason."""
    text = ARCHITECTURE.read_text(encoding="utf-8")
    start = text.index("Files over 500 lines")
    exceptions = text[start: text.index("\n\n", start)]
    long = {_rel(p): len(p.read_text().splitlines()) for p in MODULES}
    unnamed = {f: n for f, n in long.items() if n > MAX_LINES and f"`{f}`" not in exceptions}
    assert not unnamed, f"modules over {MAX_LINES} lines not named in docs/architecture.md: {unnamed}"


def test_the_parser_imports_no_plotting():
    """``minirotor --help`` builds the parser from every verb module: none may import matplotlib on load."""
    code = ("import sys; from minirotor.cli import build_parser; build_parser(); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib' "
            "or m.startswith(('minirotor.plotting', 'minirotor.report'))))")
    env = {**os.environ, "PYTHONPATH": str(SRC.parent) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"
