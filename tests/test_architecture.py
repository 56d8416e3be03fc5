"""The import graph of the package: no cycles, and each layer imports only the layers beneath it.

Every module of the package (each .py file of the folders pyproject.toml maps into `coatimpact`) is parsed with
`ast`; its imports, at module level and inside functions, absolute or relative, are resolved to project modules
as the run key's source closure resolves them (`coatimpact.runs.provenance.imported_names`). The layers, from
the bottom: `analytic` (the paper's theory), `meshing`, `calculix` (the CalculiX decks, ccx's runs and their
results), `fem` (the solvers), `runs` (store, sweeps, provenance), `calibration`, `verification`, and the front
(`coatimpact.cli`, `coatimpact.prediction`).
"""
import functools
import tomllib
from pathlib import Path

from coatimpact.runs.provenance import imported_names, is_project_name, module_file, module_name

ROOT = Path(__file__).resolve().parents[1]

#: The layers from the bottom up ('' is the front): a module imports from its own layer and those before it only.
ORDER = ("analytic", "meshing", "calculix", "fem", "runs", "calibration", "verification", "")
#: Layer -> the layers it must not import (the named rules; ORDER implies them all).
FORBIDDEN = {
    "meshing": {"fem"},
    "calculix": {"fem", "runs", "calibration", "verification"},
    "runs": {"calibration", "verification"},
    "calibration": {"verification"},
    "analytic": {"fem", "meshing", "calculix", "runs", "calibration", "verification"},
}


def package_folders(root: Path = ROOT) -> dict[str, Path]:
    """Package name -> its folder, from pyproject.toml's packages and package-dir (a subpackage without an entry
    of its own lies under its parent's folder)."""
    tool = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    dirs = tool.get("package-dir", {})
    out = {}
    for package in tool["packages"]:
        parts = package.split(".")
        for n in range(len(parts), 0, -1):
            base = ".".join(parts[:n])
            if base in dirs:
                out[package] = root / dirs[base] / Path(*parts[n:])
                break
        else:
            out[package] = root / Path(*parts)
    return out


def project_files(root: Path = ROOT) -> list[str]:
    """Every module file of the package, relative to the repository, sorted."""
    return sorted({p.relative_to(root).as_posix() for folder in package_folders(root).values()
                   for p in folder.glob("*.py")})


#: The subpackages of `coatimpact` (analytic, meshing, calculix, fem, runs, calibration, verification).
LAYERS = frozenset(p.split(".")[1] for p in package_folders() if "." in p)


@functools.cache
def import_graph(root: Path = ROOT) -> dict[str, dict[str, int]]:
    """Module -> {imported project module: the line of the first such import} (read once per session)."""
    graph = {}
    for rel in project_files(root):
        name, _ = module_name(rel)
        edges = graph.setdefault(name, {})
        for line, target in sorted(imported_names(root, rel)):
            target_file = module_file(root, target) if is_project_name(target) else None
            if target_file is not None:
                edges.setdefault(module_name(target_file)[0], line)
    return graph


def strongly_connected(graph: dict[str, dict]) -> list[list[str]]:
    """The strongly connected components of `graph` (Tarjan), each sorted."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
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
            out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def cycle_in(graph: dict[str, dict], component: list[str]) -> list[str]:
    """One cycle through the first module of a strongly connected component, [a, b, ..., a]: the shortest way
    back to it (breadth first)."""
    start, members = component[0], set(component)
    came_from, frontier = {start: None}, [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph.get(v, ())):
                if w == start:
                    path = [v]
                    while came_from[path[-1]] is not None:
                        path.append(came_from[path[-1]])
                    return [*reversed(path), start]
                if w in members and w not in came_from:
                    came_from[w] = v
                    nxt.append(w)
        frontier = nxt
    return [start]


def cyclic_components(graph: dict[str, dict]) -> list[list[str]]:
    """The strongly connected components that hold a cycle (several modules, or a module importing itself)."""
    return [c for c in strongly_connected(graph) if len(c) > 1 or c[0] in graph.get(c[0], ())]


def cycles(graph: dict[str, dict]) -> list[list[str]]:
    """One cycle per cyclic component."""
    return [cycle_in(graph, c) for c in cyclic_components(graph)]


def describe(graph: dict[str, dict], cycle: list[str]) -> str:
    """'a (line 3) -> b (line 7) -> a': each arrow with the line of the import that makes it."""
    steps = [f"{a} (line {graph[a][b]})" for a, b in zip(cycle, cycle[1:])]
    return " -> ".join(steps + cycle[-1:])


def layer(module: str) -> str:
    """The layer of a project module: its subpackage ('fem' for coatimpact.fem.static), '' for the front
    (coatimpact, coatimpact.cli, coatimpact.prediction)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else ""


def imports_where(graph: dict[str, dict], bad) -> list[str]:
    """'a (line n) imports b' for every edge a -> b of `graph` with bad(layer of a, layer of b)."""
    return [f"{a} (line {line}) imports {b}" for a, edges in sorted(graph.items()) for b, line in sorted(edges.items())
            if bad(layer(a), layer(b))]


def upward_imports(graph: dict[str, dict], order: tuple = ORDER) -> list[str]:
    """The imports of a module from a layer above its own in `order`."""
    return imports_where(graph, lambda a, b: order.index(b) > order.index(a))


def violations(graph: dict[str, dict], rules: dict[str, set] = FORBIDDEN) -> list[str]:
    """The imports from a layer into one that `rules` forbids it."""
    return imports_where(graph, lambda a, b: b in rules.get(a, ()))


# --- the checker itself ---------------------------------------------------------------------------------------

def test_the_graph_sees_every_kind_of_import():
    graph = import_graph()
    assert len(graph) > 60 and all(is_project_name(m) for m in graph)
    assert "coatimpact.meshing.coated_plate" in graph["coatimpact.fem.static"]        # module level, absolute
    assert "coatimpact.fem.contact" in graph["coatimpact.fem.static"]                 # relative
    assert "coatimpact.runs.provenance" in graph["coatimpact.runs.store"]             # relative, from the front folder
    assert "coatimpact.fem.dynamic" in graph["coatimpact.runs.sweep"]                 # function level
    assert "coatimpact.runs.sweep" in graph["coatimpact.verification.studies.fig6"]   # a subpackage's module


def test_the_cycle_finder_reports_a_cycle_with_its_lines():
    graph = {"a": {"b": 3}, "b": {"c": 5}, "c": {"a": 7, "d": 1}, "d": {}, "e": {"e": 2}}
    assert sorted(cycles(graph)) == [["a", "b", "c", "a"], ["e", "e"]]
    assert describe(graph, ["a", "b", "c", "a"]) == "a (line 3) -> b (line 5) -> c (line 7) -> a"
    assert cycles({"a": {"b": 1}, "b": {}}) == []


def test_the_layers_are_read_from_the_module_names():
    assert layer("coatimpact.fem.static") == "fem" and layer("coatimpact.fem") == "fem"
    assert layer("coatimpact.runs.sweep") == "runs" and layer("coatimpact.verification.studies.fig6") == "verification"
    assert layer("coatimpact.cli") == "" and layer("coatimpact") == ""
    assert violations({"coatimpact.meshing.x": {"coatimpact.fem.y": 4}}) == [
        "coatimpact.meshing.x (line 4) imports coatimpact.fem.y"]
    graph = {"coatimpact.fem.x": {"coatimpact.runs.y": 2, "coatimpact.analytic.z": 3},
             "coatimpact.cli": {"coatimpact.fem.x": 1}}
    assert upward_imports(graph) == ["coatimpact.fem.x (line 2) imports coatimpact.runs.y"]


def test_every_subpackage_has_its_place_in_the_layers():
    assert set(ORDER) == LAYERS | {""}


# --- the package ----------------------------------------------------------------------------------------------

def test_no_import_cycles():
    graph = import_graph()
    found = cyclic_components(graph)
    assert not found, "import cycles:\n" + "\n".join(
        f"{describe(graph, cycle_in(graph, c))} (the modules on cycles with it: {', '.join(c)})" for c in found)


def test_meshing_imports_nothing_from_fem():
    bad = [v for v in violations(import_graph()) if v.startswith("coatimpact.meshing")]
    assert not bad, "\n".join(bad)


def test_calculix_imports_nothing_from_fem_runs_calibration_or_verification():
    bad = [v for v in violations(import_graph()) if v.startswith("coatimpact.calculix")]
    assert not bad, "\n".join(bad)


def test_runs_import_nothing_from_calibration_or_verification():
    bad = [v for v in violations(import_graph()) if v.startswith("coatimpact.runs")]
    assert not bad, "\n".join(bad)


def test_calibration_imports_nothing_from_verification():
    bad = [v for v in violations(import_graph()) if v.startswith("coatimpact.calibration")]
    assert not bad, "\n".join(bad)


def test_each_layer_imports_only_the_layers_beneath_it():
    bad = upward_imports(import_graph())
    assert not bad, "\n".join(bad)


def test_analytic_imports_nothing_from_the_other_layers():
    bad = [v for v in violations(import_graph()) if v.startswith("coatimpact.analytic")]
    assert not bad, "\n".join(bad)
