"""How much a stretch of history adds to the repository, per folder: what a checkout holds (the files'
bytes at BASE and at HEAD) and what git stores for it (the objects new since BASE, as this clone keeps
them: zlib, deltas once packed). The measure behind "no issue's data adds more than 40 MB". A folder
moved in the stretch shows as a loss in one row and a gain in another; the stored bytes follow content.

    python scripts/repo_growth.py BASE [HEAD] [--depth 2] [--under results] [--repo .]
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _git(repo: Path, *args: str, stdin: str | None = None) -> str:
    return subprocess.run(["git", "-C", str(repo), *args], input=stdin, capture_output=True, text=True,
                          check=True).stdout


def folder_of(path: str, depth: int) -> str:
    """The path's first `depth` parts, or the path's folder where it has fewer (a top-level file: '.')."""
    parts = path.split("/")[:-1]
    return "/".join(parts[:depth]) or "."


def tree_bytes(repo: Path, commit: str, depth: int, under: str = "") -> dict[str, int]:
    """Bytes of the files at `commit`, per folder."""
    sizes: dict[str, int] = defaultdict(int)
    for line in _git(repo, "ls-tree", "-r", "-l", commit, *([under] if under else [])).splitlines():
        meta, path = line.split("\t", 1)
        _mode, kind, _sha, size = meta.split()
        if kind == "blob":
            sizes[folder_of(path, depth)] += int(size)
    return sizes


COMMITS = "(commits)"


def new_object_bytes(repo: Path, base: str, head: str, depth: int, under: str = "") -> dict[str, int]:
    """Bytes on disk of the objects reachable from `head` and not from `base`: a file's under the
    folder of the path git first names it by (kept under two names, it is counted once), a folder's
    listing under its parent's, the commits under COMMITS."""
    listing = _git(repo, "rev-list", "--objects", f"{base}..{head}", *(["--", under] if under else []))
    where = {}
    for line in listing.splitlines():
        sha, sep, path = line.partition(" ")          # a commit has no path, the root folder ""
        where[sha] = folder_of(path, depth) if path else ("." if sep else COMMITS)
    sizes: dict[str, int] = defaultdict(int)
    out = _git(repo, "cat-file", "--batch-check=%(objectname) %(objecttype) %(objectsize:disk)", stdin="\n".join(where))
    for line in out.splitlines():
        sha, kind, size = line.split()
        sizes[COMMITS if kind == "commit" else where[sha]] += int(size)
    return sizes


def main(argv=None) -> int:
    a = argparse.ArgumentParser(prog="python scripts/repo_growth.py", description=__doc__.split("\n")[0])
    a.add_argument("base", help="the commit before the stretch (e.g. an issue's first commit^)")
    a.add_argument("head", nargs="?", default="HEAD")
    a.add_argument("--depth", type=int, default=2, help="folder depth of the rows (2: results/<grid>)")
    a.add_argument("--under", default="", help="only files under this folder (e.g. results)")
    a.add_argument("--repo", type=Path, default=ROOT, help="the repository (this checkout)")
    args = a.parse_args(argv)
    try:
        for c in (args.base, args.head):
            _git(args.repo, "rev-parse", "--verify", "--quiet", f"{c}^{{commit}}")
    except subprocess.CalledProcessError:
        print(f"error: {c!r} is not a commit of this repository", file=sys.stderr)
        return 2
    before, after = (tree_bytes(args.repo, c, args.depth, args.under) for c in (args.base, args.head))
    stored = new_object_bytes(args.repo, args.base, args.head, args.depth, args.under)
    rows = sorted(set(before) | set(after) | set(stored),
                  key=lambda k: -(abs(after.get(k, 0) - before.get(k, 0)) + stored.get(k, 0)))
    mb = lambda b: f"{b / 1e6:9.2f}"  # noqa: E731
    print(f"{'folder':48s} {'files MB':>9s} {'growth':>9s} {'stored':>9s}")
    for k in rows:
        grow = after.get(k, 0) - before.get(k, 0)
        if grow or stored.get(k):
            print(f"{k:48s} {mb(after.get(k, 0))} {mb(grow)} {mb(stored.get(k, 0))}")
    print(f"{'all':48s} {mb(sum(after.values()))} {mb(sum(after.values()) - sum(before.values()))} "
          f"{mb(sum(stored.values()))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
