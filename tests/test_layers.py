"""The package is layered: no import inside a function dodges an import cycle.

An import inside a function is allowed to defer a heavy or optional library
(matplotlib, Ray, the CLI's commands), never to reach a module that imports,
at its top level and through other modules' top levels, the module the
function is in: that is a cycle, and the shared code belongs in a lower
module that both import. The graph is read from the source (ast), so the
check costs no imports; a package's __init__ is counted where a module
imports names from it, not where a submodule's import runs it (Python has
it partly initialised by then)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "python"


def _modules() -> dict[str, tuple[Path, bool]]:
    out = {}
    for p in (SRC / "uavsearch").rglob("*.py"):
        parts = list(p.relative_to(SRC).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (p, is_pkg)
    return out


MODULES = _modules()


def _targets(module: str, is_pkg: bool, node: ast.ImportFrom | ast.Import) -> list[str]:
    """The package's modules an import statement of `module` imports."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name in MODULES]
    if node.level == 0:
        if not (node.module or "").startswith("uavsearch"):
            return []
        base = node.module or ""
    else:
        pkg = module.split(".") if is_pkg else module.split(".")[:-1]
        base = ".".join(pkg[: len(pkg) - (node.level - 1)] + ([node.module] if node.module else []))
    out = []
    for a in node.names:
        if f"{base}.{a.name}" in MODULES:
            out.append(f"{base}.{a.name}")
        elif base in MODULES and a.name != "_core":  # a name defined in a package's __init__
            out.append(base)
    return out


def _imports() -> tuple[dict[str, set[str]], list[tuple[str, int, str]]]:
    """Each module's top-level imports of the package's modules, and every
    import inside a function: (module, line, imported module)."""
    top: dict[str, set[str]] = {}
    inner: list[tuple[str, int, str]] = []
    for module, (path, is_pkg) in MODULES.items():
        found: set[str] = set()

        def walk(node: ast.AST, in_function: bool) -> None:
            for child in ast.iter_child_nodes(node):
                if isinstance(child, ast.If) and isinstance(child.test, ast.Name) and child.test.id == "TYPE_CHECKING":
                    continue
                if isinstance(child, (ast.Import, ast.ImportFrom)):
                    targets = _targets(module, is_pkg, child)
                    if in_function:
                        inner.extend((module, child.lineno, t) for t in targets)
                    else:
                        found.update(targets)
                walk(child, in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

        walk(ast.parse(path.read_text(encoding="utf-8")), False)
        top[module] = found
    return top, inner


def _reach(top: dict[str, set[str]], start: str) -> set[str]:
    seen, stack = set(), [start]
    while stack:
        m = stack.pop()
        if m not in seen:
            seen.add(m)
            stack.extend(top.get(m, ()))
    return seen


def test_the_graph_sees_the_package():
    top, inner = _imports()
    # A check that finds nothing because it reads nothing would pass: it reads these.
    assert len(MODULES) > 50 and "uavsearch.replay.check" in top["uavsearch.replay.record"]
    assert "uavsearch.scenario" in _reach(top, "uavsearch.mission") and len(inner) > 50


def test_no_import_inside_a_function_dodges_a_cycle():
    top, inner = _imports()
    cycles = [f"{m.replace('.', '/')}.py:{line} imports {t} inside a function, and {t} imports {m}"
              for m, line, t in inner if t != m and m in _reach(top, t)]
    assert cycles == []


def test_the_check_finds_a_cycle_dodged(monkeypatch):
    # The same check on a package where a imports b at its top and b imports a in a function.
    fake = {"uavsearch.a": (Path("a.py"), False), "uavsearch.b": (Path("b.py"), False)}
    sources = {"a.py": "from .b import g\n", "b.py": "def g():\n    from .a import f\n    return f\n"}
    monkeypatch.setattr(__import__(__name__), "MODULES", fake)
    monkeypatch.setattr(Path, "read_text", lambda self, encoding=None: sources[self.name])
    top, inner = _imports()
    assert inner == [("uavsearch.b", 2, "uavsearch.a")] and "uavsearch.b" in _reach(top, "uavsearch.a")
    with pytest.raises(AssertionError):
        test_no_import_inside_a_function_dodges_a_cycle()
