"""cpg_lab/app/code_version.py: a run names the code that made it — a checkout's commit, marked
where its tracked files changed, or the installed package outside a checkout."""
from __future__ import annotations

import re
import shutil
import subprocess
from importlib import metadata

import pytest

from cpg_lab.app.code_version import code_version

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="needs git")


def git(root, *args):
    subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t", *args],
                   check=True, capture_output=True)


def test_a_checkout_is_named_by_its_commit_and_marked_where_tracked_files_changed(tmp_path):
    git(tmp_path, "init", "-q")
    (tmp_path / "model.py").write_text("x = 1\n")
    git(tmp_path, "add", "model.py")
    git(tmp_path, "commit", "-qm", "one")
    head = subprocess.run(["git", "-C", str(tmp_path), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()
    assert re.fullmatch(r"[0-9a-f]{40}", head)
    assert code_version.__wrapped__(tmp_path) == head
    (tmp_path / "outputs.csv").write_text("a run's output\n")            # untracked: still the commit
    assert code_version.__wrapped__(tmp_path) == head
    (tmp_path / "model.py").write_text("x = 2\n")                        # a tracked file changed
    assert code_version.__wrapped__(tmp_path) == head + "+changes"


def test_outside_a_checkout_the_installed_package_is_named(tmp_path):
    assert code_version.__wrapped__(tmp_path) == f"cpg_lab {metadata.version('cpg_lab')}"
