"""The package's imports form layers: no module imports itself back through others (a circle), and no part of the
package imports a part of its own tier or above (an arrow back up).

Every ``import`` / ``from … import`` counts, wherever it sits (module level, inside a function, under
``TYPE_CHECKING``), so a deferred import cannot hide a cycle. ``from pkg import name`` is an edge to
the submodule ``pkg.name`` when there is one, else to ``pkg``; importing a submodule is not counted as
an edge to its parent package (as in grimp / import-linter).
"""

from __future__ import annotations

import ast
from pathlib import Path

import priorlib

PACKAGE = "priorlib"
PACKAGE_DIR = Path(priorlib.__file__).parent

#: Bottom to top: a part of the package (a sub-package or a top-level module) imports from a lower tier only.
TIERS = (
    ("paths", "numerics", "progress", "config", "profiles", "stats", "rewards"),
    ("plotting", "runs", "notebooks", "envs", "mdp"),
    ("srl", "report", "slam"),
    ("homomorphism", "agents", "planning"),
    ("experiments",),
    ("cli",),
    ("__main__",),
)
TIER = {name: i for i, names in enumerate(TIERS) for name in names}


def module_names(package_dir: Path, package: str) -> dict[str, Path]:
    """Dotted name -> file of every module under ``package_dir`` (``__init__.py`` is the package itself)."""
    out = {}
    for path in sorted(package_dir.rglob("*.py")):
        parts = list(path.relative_to(package_dir).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join([package, *parts])] = path
    return out


def _resolve(name: str, known: dict[str, Path]) -> str | None:
    """The longest known module that ``name`` is or lies in; None outside the package."""
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def import_graph(package_dir: Path, package: str) -> dict[str, set[str]]:
    """Module -> the modules of the same package it imports anywhere in its source (relative imports resolved)."""
    known = module_names(package_dir, package)
    graph: dict[str, set[str]] = {}
    for mod, path in known.items():
        is_pkg = path.name == "__init__.py"
        edges: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base_parts = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    base_parts = base_parts[:len(base_parts) - (node.level - 1)]
                    base = ".".join(base_parts + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base for alias in node.names]
            else:
                continue
            edges |= {t for t in (_resolve(name, known) for name in targets) if t is not None and t != mod}
        graph[mod] = edges
    return graph


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (``[a, b, …, a]``) per strongly connected component of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                components.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_cycle_in(graph, comp) for comp in components]


def _cycle_in(graph: dict[str, set[str]], comp: list[str]) -> list[str]:
    """A shortest cycle through the first module of a strongly connected component (breadth-first)."""
    start, members = comp[0], set(comp)
    parent: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(parent[path[-1]])
                    return [*reversed(path), start]
                if w not in parent:
                    parent[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"no cycle through {start} in {comp}")


def part(module: str) -> str | None:
    """The part of the package a module belongs to (``priorlib.slam.vec`` → ``slam``; the package's face: None)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def upward_arrows(graph: dict[str, set[str]]) -> list[str]:
    """Every edge from one part of the package to another of the same tier or above."""
    bad = []
    for mod, targets in sorted(graph.items()):
        for t in sorted(targets):
            a, b = part(mod), part(t)
            if a is not None and b is not None and a != b and TIER[b] >= TIER[a]:
                bad.append(f"{mod} -> {t} ({a} is tier {TIER[a]}, {b} tier {TIER[b]})")
    return bad


def test_every_part_of_the_package_has_a_tier():
    parts = {part(m) for m in import_graph(PACKAGE_DIR, PACKAGE)} - {None}
    assert parts <= set(TIER), f"add to TIERS: {sorted(parts - set(TIER))}"


def test_the_package_has_no_import_cycle():
    graph = import_graph(PACKAGE_DIR, PACKAGE)
    assert "priorlib.envs.maps" in graph and "priorlib.report.store" in graph, sorted(graph)
    cycles = find_cycles(graph)
    assert not cycles, "import cycles in priorlib:\n" + "\n".join("  " + " -> ".join(c) for c in cycles)


def test_no_import_runs_back_up_the_tiers():
    assert upward_arrows(import_graph(PACKAGE_DIR, PACKAGE)) == []


def test_checker_sees_deferred_and_relative_imports(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from pkg.a import A\n")
    (pkg / "a.py").write_text("from pkg import b\nA = 1\n")
    (pkg / "b.py").write_text("def f():\n    from .sub import c\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "c.py").write_text("import os\nif False:\n    from .. import a\n")
    (pkg / "d.py").write_text("import pkg.sub.c\nfrom . import a as alias\n")
    graph = import_graph(pkg, "pkg")
    assert graph == {"pkg": {"pkg.a"}, "pkg.a": {"pkg.b"}, "pkg.b": {"pkg.sub.c"}, "pkg.sub": set(),
                     "pkg.sub.c": {"pkg.a"}, "pkg.d": {"pkg.sub.c", "pkg.a"}}
    assert find_cycles(graph) == [["pkg.a", "pkg.b", "pkg.sub.c", "pkg.a"]]
    graph["pkg.b"] = set()
    assert find_cycles(graph) == []


def test_an_arrow_up_is_found_even_inside_a_function(tmp_path):
    pkg = tmp_path / "priorlib"
    for sub in ("report", "experiments"):
        (pkg / sub).mkdir(parents=True)
        (pkg / sub / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "report" / "gallery.py").write_text("def h():\n    from priorlib.experiments import CHAPTERS\n")
    (pkg / "experiments" / "ch02.py").write_text("from priorlib.report import gallery\n")
    assert upward_arrows(import_graph(pkg, "priorlib")) == [
        "priorlib.report.gallery -> priorlib.experiments (report is tier 2, experiments tier 4)"]
