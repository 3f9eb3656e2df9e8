"""No import cycles in ``src/`` and ``orchestration/``, and no module there over 400 lines.

The graph is read from the modules' own source with :mod:`ast` (nothing is imported): every
``import`` and ``from ... import`` statement, also those inside functions, relative imports resolved
against the importing module's package. ``from pkg import name`` counts as an import of the module
``pkg.name`` when that module exists, else of ``pkg``. Only edges between the project's own modules
are kept; importing ``a.b.c`` is an edge to ``a.b.c`` only (the packages ``a`` and ``a.b`` that
Python initialises on the way are not edges, else every package ``__init__`` that re-exports a
submodule would be a "cycle").
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MAX_LINES = 400  # a longer module is split by concern: no exception


def module_name(path: Path, root: Path) -> str:
    """Dotted module name of ``path`` under the import root ``root`` (``pkg/__init__.py`` -> ``pkg``)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def discover(folders: dict[Path, Path]) -> dict[str, Path]:
    """Module name -> file for every ``*.py`` under each folder (key), named relative to its root (value)."""
    modules = {}
    for folder, root in folders.items():
        for path in sorted(folder.rglob("*.py")):
            if any(part.endswith(".egg-info") or part == "__pycache__" for part in path.parts):
                continue
            modules[module_name(path, root)] = path
    return modules


def imports(source: str, module: str, is_package: bool) -> list[tuple[str, tuple[str, ...] | None]]:
    """Every import statement of ``source`` (the code of ``module``), also inside functions, as
    ``(module, None)`` for ``import module`` and ``(base, names)`` for ``from base import names``,
    with relative bases resolved against the package of ``module``."""
    package = module if is_package else module.rpartition(".")[0]
    found: list[tuple[str, tuple[str, ...] | None]] = []
    for node in ast.walk(ast.parse(source)):  # walks function bodies too
        if isinstance(node, ast.Import):
            found += [(alias.name, None) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".") if package else []
                if node.level - 1 > len(parts):
                    raise ValueError(f"{module}: relative import beyond the top-level package")
                parts = parts[:len(parts) - (node.level - 1)]
                base = ".".join(parts + ([node.module] if node.module else []))
            found.append((base, tuple(alias.name for alias in node.names)))
    return found


def import_graph(modules: dict[str, Path]) -> dict[str, set[str]]:
    """Module -> the project modules it imports (edges only between keys of ``modules``).

    ``from base import name`` is an edge to the module ``base.name`` if there is one, else to ``base``.
    """
    graph = {}
    for name, path in modules.items():
        targets = set()
        for base, names in imports(path.read_text(encoding="utf-8"), name, path.name == "__init__.py"):
            if names is None:
                targets.add(base)
            else:
                targets.update(f"{base}.{n}" if f"{base}.{n}" in modules else base for n in names)
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as ``[a, b, ..., a]``, or None if it has none (iterative DFS)."""
    WHITE, GREY, BLACK = 0, 1, 2
    colour = {node: WHITE for node in graph}
    for start in sorted(graph):
        if colour[start] != WHITE:
            continue
        path = [start]
        stack = [iter(sorted(graph[start]))]
        colour[start] = GREY
        while stack:
            child = next(stack[-1], None)
            if child is None:
                colour[path.pop()] = BLACK
                stack.pop()
                continue
            state = colour.get(child, BLACK)  # an edge out of the graph cannot close a cycle
            if state == GREY:
                return path[path.index(child):] + [child]
            if state == WHITE:
                colour[child] = GREY
                path.append(child)
                stack.append(iter(sorted(graph.get(child, ()))))
    return None


PROJECT_FOLDERS = {ROOT / "src": ROOT / "src", ROOT / "orchestration": ROOT}


def project_graph() -> dict[str, set[str]]:
    return import_graph(discover(PROJECT_FOLDERS))


# -- the finder itself ---------------------------------------------------------------------------------
def test_cycle_finder_on_small_graphs():
    assert find_cycle({}) is None
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None  # a diamond is no cycle
    cycle = find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}})
    assert cycle is not None and cycle[0] == cycle[-1] and set(cycle) == {"a", "b", "c"}
    assert find_cycle({"x": {"x"}}) == ["x", "x"]
    # a cycle reached only late in the DFS, behind an acyclic part
    cycle = find_cycle({"a": {"b"}, "b": set(), "m": {"n"}, "n": {"o"}, "o": {"n"}})
    assert cycle == ["n", "o", "n"]


def test_graph_builder_finds_a_cycle_through_relative_imports_inside_functions(tmp_path):
    """A cycle of the kind the CLI once had: cli imports campaign at the top, campaign imports cli in a function."""
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from .leaf import VALUE\n")
    (pkg / "sub" / "leaf.py").write_text("VALUE = 1\n")
    (pkg / "cli.py").write_text("from . import campaign\nfrom .sub import VALUE\n")
    (pkg / "campaign.py").write_text("import json\n\ndef run():\n    from .cli import main\n    return main\n")
    graph = import_graph(discover({pkg: tmp_path}))
    assert graph["pkg.cli"] == {"pkg.campaign", "pkg.sub"}
    assert graph["pkg.sub"] == {"pkg.sub.leaf"}  # the package re-exporting its submodule: no cycle
    assert graph["pkg.campaign"] == {"pkg.cli"}  # found inside the function, resolved, json dropped
    cycle = find_cycle(graph)
    assert cycle is not None and set(cycle) == {"pkg.cli", "pkg.campaign"}
    # two levels up, `from .. import x`, and `import a.b` forms
    (pkg / "sub" / "leaf.py").write_text("def f():\n    from .. import cli\n    import pkg.campaign\n")
    graph = import_graph(discover({pkg: tmp_path}))
    assert graph["pkg.sub.leaf"] == {"pkg.cli", "pkg.campaign"}
    (pkg / "sub" / "leaf.py").write_text("class C:\n    def f(self):\n        from ..campaign import run\n")
    graph = import_graph(discover({pkg: tmp_path}))
    assert graph["pkg.sub.leaf"] == {"pkg.campaign"}
    assert find_cycle(graph) is not None  # still cli <-> campaign


# -- the project ---------------------------------------------------------------------------------------
def test_no_import_cycles_in_src_and_orchestration():
    graph = project_graph()
    # the scan saw the project (a broken discovery would pass vacuously)
    assert {"orchestration.master", "orthoglide.cli.app", "orthoglide_model.plant", "fmu_support"} <= set(graph)
    assert "orthoglide.cli.campaign" in graph["orthoglide.cli.app"]
    assert "orthoglide.campaigns.paper" in graph["orthoglide.cli.campaign"]  # an import inside a function
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_module_is_over_400_lines():
    # the product's modules, and the benchmarks', scripts' and tests' too
    modules = discover({**PROJECT_FOLDERS, **{ROOT / name: ROOT for name in ("bench", "scripts", "tests")}})
    assert {"orchestration.component", "orthoglide.analysis.metrics", "orthoglide_model.plant",
            "bench.stress_pythonfmu", "tests.native.native_helpers"} <= set(modules)
    too_long = [f"{path.relative_to(ROOT)} ({lines} lines)" for path in modules.values()
                if (lines := path.read_text(encoding="utf-8").count("\n")) > MAX_LINES]
    assert not too_long, f"split these modules by concern (at most {MAX_LINES} lines each): " + ", ".join(too_long)


def test_the_master_imports_no_project_package_but_the_error_base():
    """orchestration drives every FMU as a black box: FMPy, itself and the error base only."""
    graph = project_graph()
    master = {name for name in graph if name == "orchestration" or name.startswith("orchestration.")}
    assert {"orchestration.master", "orchestration.errors"} <= master
    foreign = {f"{name} -> {target}" for name in master for target in graph[name]
               if target not in master and target != "orthoglide_errors"}
    assert not foreign, sorted(foreign)


def test_the_error_base_imports_no_project_module():
    assert project_graph()["orthoglide_errors"] == set()
