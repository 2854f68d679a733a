"""The layer rule and the absence of import cycles, on the import graph of the project.

Layers, bottom to top (a package may import only the ones listed for it)::

    solver    -> (nothing of ours)
    research  -> solver
    app       -> solver
    worker    -> solver, app
    cli       -> solver, app, worker, research   (the composition root)

The graph is grimp's: every ``import`` statement, function-level (lazy) and
``TYPE_CHECKING`` ones included, so a deferred import cannot hide a dependency.
"""

from __future__ import annotations

from collections.abc import Iterable

import grimp
import pytest

PACKAGES = ("solver", "research", "app", "worker", "cli")
MAY_IMPORT = {
    "solver": set(),
    "research": {"solver"},
    "app": {"solver"},
    "worker": {"solver", "app"},
    "cli": {"solver", "app", "worker", "research"},
}


@pytest.fixture(scope="module")
def graph() -> grimp.ImportGraph:
    return grimp.build_graph(*PACKAGES, cache_dir=None)


def _top(module: str) -> str:
    return module.split(".", 1)[0]


def _where(graph: grimp.ImportGraph, importer: str, imported: str) -> str:
    lines = sorted(
        d["line_number"] for d in graph.get_import_details(importer=importer, imported=imported)
    )
    return f"{importer} -> {imported} (line {', '.join(map(str, lines))})"


def strongly_connected_components(nodes: Iterable[str], successors) -> list[list[str]]:
    """Tarjan's algorithm, iterative; the components with a cycle (two or more modules,
    or one that imports itself), each sorted, in a stable order."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    cyclic: list[list[str]] = []
    counter = 0
    for root in sorted(nodes):
        if root in index:
            continue
        work = [(root, iter(sorted(successors(root))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(successors(child)))))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1 or node in successors(node):
                        cyclic.append(sorted(component))
    return sorted(cyclic)


def describe_cycle(graph: grimp.ImportGraph, component: list[str]) -> str:
    """One cycle through the component, edge by edge with the importing lines."""
    start = component[0]
    members = set(component)
    nxt = min(m for m in graph.find_modules_directly_imported_by(start) if m in members)
    chain = [start] if nxt == start else [start, *graph.find_shortest_chain(nxt, start)]
    return "; ".join(_where(graph, a, b) for a, b in zip(chain, chain[1:], strict=False))


def test_the_graph_holds_every_package_and_the_lazy_imports(graph) -> None:
    assert {_top(m) for m in graph.modules} == set(PACKAGES)
    # a function-level import (inside `coroflow worker`) is an edge of the graph
    assert graph.direct_import_exists(importer="cli.service", imported="worker.celery_app")
    assert "cli.main" in graph.modules and "research.seed_study" in graph.modules


@pytest.mark.parametrize("package", PACKAGES)
def test_layer_rule(graph, package: str) -> None:
    forbidden = set(PACKAGES) - MAY_IMPORT[package] - {package}
    offending = [
        _where(graph, importer, imported)
        for importer in sorted(graph.find_descendants(package) | {package})
        for imported in sorted(graph.find_modules_directly_imported_by(importer))
        if _top(imported) in forbidden
    ]
    assert not offending, f"{package} may import only {sorted(MAY_IMPORT[package])}: " + (
        "; ".join(offending)
    )


def test_no_import_cycles(graph) -> None:
    cycles = strongly_connected_components(graph.modules, graph.find_modules_directly_imported_by)
    assert not cycles, "import cycles: " + " | ".join(describe_cycle(graph, c) for c in cycles)


def test_the_cycle_check_finds_cycles() -> None:
    g = grimp.ImportGraph()
    for importer, imported in [("p.a", "p.b"), ("p.b", "p.c"), ("p.c", "p.a"), ("p.c", "p.d")]:
        g.add_import(importer=importer, imported=imported, line_number=1, line_contents="import")
    g.add_import(importer="p.e", imported="p.e", line_number=3, line_contents="import p.e")
    found = strongly_connected_components(g.modules, g.find_modules_directly_imported_by)
    assert found == [["p.a", "p.b", "p.c"], ["p.e"]]
    assert describe_cycle(g, found[0]) == (
        "p.a -> p.b (line 1); p.b -> p.c (line 1); p.c -> p.a (line 1)"
    )
    g.remove_import(importer="p.c", imported="p.a")
    assert strongly_connected_components(g.modules, g.find_modules_directly_imported_by) == [
        ["p.e"]
    ]
