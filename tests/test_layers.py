"""Imports go one way: model → flight → ident / qualities / scaling → plotting → report → cli.

Only module-level imports count: a result's ``.plot()`` may import plotting lazily inside a function
(docs/architecture.md), and ``if TYPE_CHECKING:`` blocks import nothing at run time.
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "minirotor"
RANK = {"errors": 0, "units": 0, "constants": 0, "_typing": 0, "_json": 0, "model": 1, "flight": 2,
        "ident": 3, "qualities": 3, "scaling": 3, "plotting": 4, "report": 5, "cli": 6, "__init__": 7, "__main__": 7}
MODULES = sorted(p for p in SRC.rglob("*.py"))


def _layer(parts: list[str]) -> str:
    return parts[0].removesuffix(".py") if parts else "__init__"


def _module_level_imports(tree: ast.Module):
    for node in tree.body:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(SRC)))
def test_module_imports_only_lower_or_same_layers(path):
    rel = list(path.relative_to(SRC).parts)
    own = _layer(rel)
    package = ["minirotor", *rel[:-1]]
    for node in _module_level_imports(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = [*base, *(node.module.split(".") if node.module else [])]
            else:
                target = node.module.split(".")
        else:
            target = node.names[0].name.split(".")
        if target[0] != "minirotor":
            if own not in ("plotting", "cli", "__init__", "__main__"):
                assert target[0] != "matplotlib", f"{path.name} imports matplotlib outside minirotor.plotting"
            continue
        layer = _layer(target[1:]) if len(target) > 1 else "__init__"
        if layer == "__init__" and isinstance(node, ast.ImportFrom) and len(target) == 1:
            layer = _layer([node.names[0].name])
        assert RANK[layer] <= RANK[own], f"{'/'.join(rel)} imports {'.'.join(target)} (layer {layer} above {own})"
