"""The one-way import order profiles_db <- contact_tables <- dynamics (import-linter contracts
in pyproject.toml), checked on every test run."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_hold():
    command = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or "lint-imports"
    result = subprocess.run(
        [command, "--config", str(ROOT / "pyproject.toml")], cwd=ROOT, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


def _import_graph():
    import grimp

    return grimp.build_graph(*PACKAGES, include_external_packages=True)


#: The project's packages, lowest layer first.
PACKAGES = ("profiles_db", "contact_tables", "dynamics")


def test_no_module_imports_one_that_imports_it_back():
    # Any import statement counts, at the top or inside a function: a cycle through either is a cycle.
    graph = _import_graph()
    ours = sorted(module for module in graph.modules if module.split(".")[0] in PACKAGES)
    cycles = []
    for importer in ours:
        for imported in graph.find_modules_directly_imported_by(importer):
            if imported.split(".")[0] in PACKAGES and graph.find_shortest_chain(importer=imported, imported=importer):
                cycles.append(f"{importer} -> {imported} -> ... -> {importer}")
    assert not cycles, "\n".join(cycles)


def test_no_two_parts_of_a_package_import_each_other():
    # A part: a subpackage (dynamics._kernels, dynamics.creep) or a top-level module
    # (dynamics.config); each package's __init__, which gathers its parts, is left out.
    import graphlib

    graph = _import_graph()
    parts: dict[str, set[str]] = {}
    for module in graph.modules:
        if module.split(".")[0] not in PACKAGES or "." not in module:
            continue
        part = ".".join(module.split(".")[:2])
        needs = parts.setdefault(part, set())
        for imported in graph.find_modules_directly_imported_by(module):
            other = ".".join(imported.split(".")[:2])
            if imported.split(".")[0] in PACKAGES and "." in imported and other != part:
                needs.add(other)
    try:
        tuple(graphlib.TopologicalSorter(parts).static_order())
    except graphlib.CycleError as error:
        raise AssertionError(f"parts that import each other: {' -> '.join(error.args[1])}") from None


def test_numba_is_imported_only_inside_kernels_modules():
    graph = _import_graph()
    users = [module for module in graph.modules if "numba" in graph.find_modules_directly_imported_by(module)]
    assert users and all("._kernels" in module for module in users), users
