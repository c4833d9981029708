"""scripts/repo_growth.py on a small repository whose growth is known byte for byte."""
import importlib.util
import os
import subprocess
import sys

from conftest import ROOT

_spec = importlib.util.spec_from_file_location("repo_growth", ROOT / "scripts" / "repo_growth.py")
growth = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(growth)


def _commit(repo, files: dict[str, bytes]) -> str:
    for name, data in files.items():
        (repo / name).parent.mkdir(parents=True, exist_ok=True)
        (repo / name).write_bytes(data)
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
           "GIT_COMMITTER_EMAIL": "t@t"}
    subprocess.run(["git", "-C", str(repo), "add", "-A"], check=True)
    subprocess.run(["git", "-C", str(repo), "commit", "-q", "-m", "c"], check=True, env=env)
    return subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True, text=True,
                          check=True).stdout.strip()


def test_growth_per_folder_counts_files_and_the_blobs_new_since_base(tmp_path, capsys):
    repo = tmp_path / "r"
    repo.mkdir()
    subprocess.run(["git", "init", "-q", str(repo)], check=True)
    base = _commit(repo, {"results/a/x.bin": b"a" * 1000, "README.md": b"r" * 10})
    noise = os.urandom(5000)
    _commit(repo, {"results/b/y.bin": noise, "results/b/same.bin": noise, "results/a/x.bin": b"a" * 400})
    before, after = growth.tree_bytes(repo, base, 2), growth.tree_bytes(repo, "HEAD", 2)
    assert before == {"results/a": 1000, ".": 10}
    assert after == {"results/a": 400, "results/b": 10000, ".": 10}
    stored = growth.new_object_bytes(repo, base, "HEAD", 2)
    assert set(stored) == {"results/a", "results/b", "results", ".", growth.COMMITS}   # files, listings, commits
    assert 5000 <= stored["results/b"] < 5200        # random bytes do not compress; stored once for two names
    assert 0 < stored["results/a"] < 400             # a run of one byte does
    assert 0 < stored[growth.COMMITS] < 1000
    assert growth.main([base, "--repo", str(repo), "--under", "results"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1].split()
    assert last[0] == "all" and last[2] == f"{(400 + 10000 - 1000) / 1e6:.2f}"   # MB


def test_an_unknown_commit_is_one_line(tmp_path):
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "repo_growth.py"), "nope123", "--repo", str(ROOT)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "not a commit" in res.stderr and len(res.stderr.strip().splitlines()) == 1
