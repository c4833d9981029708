"""The layers import downwards only (docs/architecture.md): every import of cpg_lab/ and analysis/ read
with ast, those inside functions included, and no circle among their modules; the contract,
cpg_lab/records.py, imports nothing of the run, the model or the engines; the model nothing of the
engines, the engines nothing of the app; the analysis nothing that simulates or runs (cpg_lab.sim,
rollout, app, envs, replay, learners); and only the engine modules name an engine's package."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

from conftest import ROOT

PACKAGES = ("cpg_lab", "analysis")


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path) -> set[str]:
    """Every module an `import` or `from ... import` in the file names, wherever it stands."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = module_name(path) if path.name == "__init__.py" else module_name(path).rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module or ""
            found.add(stem)
            found.update(f"{stem}.{alias.name}" for alias in node.names)  # `from pkg import module`
    return found


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    files = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]
    modules = {module_name(p): p for p in files}
    edges = {}
    for name, path in modules.items():
        edges[name] = {m for m in imports_of(path) if m in modules and m != name}
    return edges


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The import circles, one per strongly connected component of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on.discard(w)
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                out.append(sorted(part))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def package_inits_of(name: str) -> set[str]:
    parts = name.split(".")
    return {".".join(parts[:k]) for k in range(1, len(parts))}


@pytest.mark.parametrize("package", ["cpg_lab", "analysis"])
def test_no_import_circle(graph, package):
    # a package's __init__ imported on the way to its modules is not an edge of ours: leave it out
    edges = {v: {w for w in ws if w not in package_inits_of(v)} for v, ws in graph.items()}
    assert [c for c in cycles(edges) if c[0].split(".")[0] == package] == []


PRODUCT = ("cpg_lab.app", "cpg_lab.envs", "cpg_lab.baselines", "cpg_lab.replay")   # above the trial


@pytest.mark.parametrize("module, below", [
    ("cpg_lab.names", ("cpg_lab", "analysis")),
    ("cpg_lab.records", (*PRODUCT, "cpg_lab.rollout", "cpg_lab.sim", "cpg_lab.model", "cpg_lab.learners",
                         "cpg_lab.cpg", "analysis")),
    ("cpg_lab.model", (*PRODUCT, "cpg_lab.rollout", "cpg_lab.sim", "cpg_lab.learners", "cpg_lab.cpg", "analysis")),
    ("cpg_lab.sim", (*PRODUCT, "cpg_lab.rollout", "cpg_lab.learners", "cpg_lab.cpg", "analysis")),
    ("cpg_lab.rollout", (*PRODUCT, "analysis")),
    ("cpg_lab.replay", ("cpg_lab.app", "cpg_lab.envs", "cpg_lab.baselines", "cpg_lab.learners", "analysis")),
    # the analysis reads records: it builds no simulation and runs nothing (docs/architecture.md)
    ("analysis", (*PRODUCT, "cpg_lab.rollout", "cpg_lab.sim", "cpg_lab.learners")),
])
def test_a_layer_imports_nothing_above_it(graph, module, below):
    mine = [m for m in graph if m == module or m.startswith(module + ".")]
    assert mine
    for m in mine:
        above = sorted(w for w in graph[m] if any(w == b or w.startswith(b + ".") for b in below))
        assert above == [], f"{m} imports {above}"


def test_only_an_engines_own_modules_import_it():
    """PyBullet is imported by its client and engine modules, MuJoCo by its engine alone, so that either
    engine runs without the other installed (tests/test_without_pybullet.py)."""
    allowed = {"pybullet": {"cpg_lab.sim.client"}, "mujoco": {"cpg_lab.sim.mujoco_engine"}}
    for path in (ROOT / "cpg_lab").rglob("*.py"):
        top = {m.split(".")[0] for m in imports_of(path)}
        for engine, modules in allowed.items():
            if engine in top:
                assert module_name(path) in modules, f"{module_name(path)} imports {engine}"


def test_no_committed_run_inside_a_package():
    """Runs are data: they live under results/, beside the packages (results/README.md), never in one."""
    import subprocess
    tracked = subprocess.run(["git", "ls-files", *PACKAGES], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.splitlines()
    assert tracked, "git ls-files found none of the packages' files"
    data = [p for p in tracked if p.endswith((".parquet", ".npz", "result.json", "identity.yaml"))]
    assert data == [], f"committed runs inside a package: {data[:3]}"
