"""Which code made a run: result.json's `code` (docs/architecture.md, "Outputs").

A run is reproducible bit for bit from its config and seed on the code that made it
(docs/physics.md, "Determinism"), so a finished run names that code: the commit of the git
checkout cpg_lab is imported from, with `+changes` where tracked files differ from it; outside a
checkout, the installed package's name and version.
"""
from __future__ import annotations

import functools
import subprocess
from importlib import metadata
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parents[2]


def _git(root: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


@functools.lru_cache(maxsize=None)
def code_version(root: Path = PACKAGE_ROOT) -> str:
    """'<commit>' or '<commit>+changes' for a git checkout at `root` (untracked files do not count:
    run outputs live beside the code); else 'cpg_lab <version>' (or 'cpg_lab, version unknown')."""
    commit = _git(root, "rev-parse", "HEAD") if (root / ".git").exists() else None
    if commit:
        changed = _git(root, "status", "--porcelain", "--untracked-files=no")
        return commit + ("" if changed == "" else "+changes")  # a status git cannot give counts as changed
    try:
        return f"cpg_lab {metadata.version('cpg_lab')}"
    except metadata.PackageNotFoundError:
        return "cpg_lab, version unknown"
