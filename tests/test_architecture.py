"""The package's shape (docs/architecture.md): layers import only downward, no module imports
itself through others, and the engine holds no names of the paper."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import grimp

ROOT = Path(__file__).resolve().parents[1]
PAPER_NAMES = re.compile(r"\b(human|exoskeleton|drill\w*|process\.F_Ee|hand_pose|handle_pose)\b")


def test_layers_import_only_downward():
    """The contract of pyproject.toml ([tool.importlinter]), checked by import-linter."""
    command = Path(sys.executable).with_name("lint-imports")
    done = subprocess.run([str(command), "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 broken" in done.stdout


def strongly_connected(graph: grimp.ImportGraph) -> list[set[str]]:
    """The import cycles of a graph: its strongly connected components of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles = []

    def visit(module: str) -> None:
        index[module] = low[module] = len(index)
        stack.append(module)
        for imported in graph.find_modules_directly_imported_by(module):
            if imported not in index:
                visit(imported)
                low[module] = min(low[module], low[imported])
            elif imported in stack:
                low[module] = min(low[module], index[imported])
        if low[module] == index[module]:
            component = set()
            while True:
                member = stack.pop()
                component.add(member)
                if member == module:
                    break
            if len(component) > 1:
                cycles.append(component)

    for module in sorted(graph.modules):
        if module not in index:
            visit(module)
    return cycles


def test_no_import_cycle():
    assert strongly_connected(grimp.build_graph("master", cache_dir=None)) == []


def test_a_cycle_is_found_where_there_is_one():
    graph = grimp.ImportGraph()
    for module in ("a", "b", "c"):
        graph.add_module(module)
    graph.add_import(importer="a", imported="b")
    graph.add_import(importer="b", imported="a")
    graph.add_import(importer="b", imported="c")
    assert strongly_connected(graph) == [{"a", "b"}]


# The engine and what runs any scenario: the co-simulation, the FMU toolbox, the run loop's
# kernels, the modules below them, and the generic run command with its figures' process (figures
# come from applications).
ENGINE = [*(ROOT / "master" / "cosim").rglob("*.*"), *(ROOT / "master" / "fmu").rglob("*.*"),
          *(ROOT / "master" / "kernels").rglob("*.*"),
          *(ROOT / "master" / name for name in ("errors.py", "locations.py", "applications.py")),
          *(ROOT / "master" / "commands" / name for name in ("run.py", "figures.py"))]


def test_the_engine_holds_no_names_of_the_paper():
    """Instance names carry no meaning to the engine: no paper FMU or variable is named there."""
    found = []
    for path in sorted(ENGINE):
        if path.suffix not in (".py", ".c", ".h"):
            continue
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            if PAPER_NAMES.search(line):
                found.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert found == []


def test_only_locations_knows_where_the_checkout_is():
    """master/locations.py is the one module that finds the project's folders; no other module
    climbs from its own file to the checkout (which an installed package does not have)."""
    climbing = re.compile(r"__file__\)?[^\n]*\.parents\[|__file__\)?[^\n]*\.parent\.parent")
    found = [f"{path.relative_to(ROOT)}:{number}"
             for path in sorted((ROOT / "master").rglob("*.py")) if path.name != "locations.py"
             for number, line in enumerate(path.read_text().splitlines(), start=1)
             if climbing.search(line)]
    assert found == []
