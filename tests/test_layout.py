"""The tree's layout: rooms by job, imports one way from the top down, no cycle, no module over 450 lines.

Imports are read from the source (every ``import`` and ``from ... import``, also inside functions),
so a lazy import counts as much as one at the top.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("cosim", "builders", "fmus")
MAX_LINES = 450
MAX_TOP_MODULES = 8

# cosim's rooms from the bottom up: a module may import from its own room and the rooms below it
COSIM_ROOMS = ("errors", "_lazy", "_filelock", "_children", "fmi", "system", "observe", "engine", "wine", "hosts",
               "analysis", "quadrotor", "batch", "sweeps", "cli", "__main__")


def _modules() -> dict[str, Path]:
    out = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The project's modules that ``name`` imports (resolved to modules of :data:`MODULES`)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{a.name}" for a in node.names] + [base]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def test_no_module_is_over_450_lines():
    long = {n: len(p.read_text(encoding="utf-8").splitlines()) for n, p in MODULES.items()}
    assert {n: lines for n, lines in long.items() if lines > MAX_LINES} == {}


def test_cosim_keeps_few_modules_at_its_top_and_every_other_in_a_room():
    top = sorted(p.name for p in (ROOT / "cosim").glob("*.py"))
    assert len(top) <= MAX_TOP_MODULES, top
    rooms = sorted(p.name for p in (ROOT / "cosim").iterdir() if p.is_dir() and p.name != "__pycache__")
    assert set(rooms) | {p.removesuffix(".py") for p in top} >= set(COSIM_ROOMS)
    assert all((ROOT / "cosim" / r / "__init__.py").is_file() for r in rooms)


def test_no_import_cycle():
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(GRAPH[node]):
            if nxt.startswith(node + "."):  # a package's __init__ re-exporting from its own modules
                continue
            if state.get(nxt) == 1:
                cycles.append(path[path.index(nxt):] + [nxt])
            elif not state.get(nxt):
                visit(nxt, path + [nxt])
        state[node] = 2

    for module in sorted(GRAPH):
        if not state.get(module):
            visit(module, [module])
    assert cycles == []


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m.startswith("cosim.")))
def test_cosim_imports_only_its_own_room_and_those_below(module):
    rank = {room: i for i, room in enumerate(COSIM_ROOMS)}
    mine = rank[_room(module)]
    upward = [m for m in GRAPH[module] if m.startswith("cosim.") and rank[_room(m)] > mine]
    assert upward == []


@pytest.mark.parametrize("room", ["errors", "fmi", "system", "observe", "engine"])
def test_the_engine_imports_nothing_of_the_application_slaves_or_builder_but_the_ssp_zip(room):
    """The engine's rooms know no quadrotor: of the project outside cosim, only the core's generic
    helpers (value checks, the unit vocabulary) and the builder's reproducible zip (SSP archives)."""
    allowed = {"fmus.core.fields", "fmus.core.units", "builders.reproducible"}
    outside = {m for name in GRAPH if name.startswith(f"cosim.{room}") for m in GRAPH[name]
               if not m.startswith("cosim")}
    assert outside <= allowed


def test_builders_import_nothing_of_cosim():
    assert {n: sorted(m for m in deps if m.startswith("cosim")) for n, deps in GRAPH.items()
            if n.startswith("builders") and any(m.startswith("cosim") for m in deps)} == {}


def test_cosim_imports_no_fmu_slave():
    slaves = {m for m in MODULES if m.startswith("fmus.") and not m.startswith("fmus.core")} | {"fmus"}
    assert {n: sorted(deps & slaves) for n, deps in GRAPH.items() if n.startswith("cosim") and deps & slaves} == {}


def test_the_core_imports_nothing_of_the_rest():
    assert {n: sorted(d) for n, deps in GRAPH.items() if n.startswith("fmus.core")
            if (d := {m for m in deps if not m.startswith("fmus.core")})} == {}


@pytest.mark.parametrize(("package", "base"), [("cosim", "CosimError"), ("builders", "BuildError")])
def test_every_exception_of_a_package_is_defined_in_its_error_module_on_one_base(package, base):
    import importlib

    defined = {}
    for name, path in MODULES.items():
        if not name.startswith(package):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef) and any(
                    isinstance(b, ast.Name) and (b.id.endswith(("Error", "Exception")) or b.id == "BaseException")
                    for b in node.bases):
                defined[node.name] = name
    assert set(defined.values()) == {f"{package}.errors"}, defined
    errors = importlib.import_module(f"{package}.errors")
    assert all(issubclass(getattr(errors, n), getattr(errors, base)) for n in defined)


def test_the_public_api_is_importable_from_its_documented_places():
    import cosim
    import cosim.quadrotor
    import cosim.sweeps

    for name in cosim.__all__:
        assert getattr(cosim, name) is not None, name
    for name in cosim.quadrotor.__all__ + cosim.sweeps.__all__:
        assert getattr(cosim.quadrotor if name in cosim.quadrotor.__all__ else cosim.sweeps, name) is not None
    assert callable(cosim.sweeps.sweep) and callable(cosim.simulate)


def test_the_imports_the_docs_show_work():
    """Every ``from cosim... import`` line of the README and docs/ runs as written."""
    import re

    lines = set()
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for block in re.findall(r"```python\n(.*?)```", doc.read_text(encoding="utf-8"), re.S):
            lines |= {ln.split("#")[0].strip() for ln in block.splitlines() if ln.startswith("from cosim")}
    assert len(lines) >= 8
    for line in sorted(lines):
        exec(line, {})
