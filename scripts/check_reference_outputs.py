"""python scripts/check_reference_outputs.py [--update]: `python -m analysis results/free_hinge`
into a temporary folder, its files compared with results/free_hinge_outputs.sha256.

Prints the wall time and every file that differs, is missing or is new; exits 1 on any difference.
SOURCE_DATE_EPOCH=0 pins the date matplotlib writes into PDF files, so that every file, PDFs
included, is byte-identical from one run to the next. --update rewrites the list (after a change
that is meant to change the outputs; name the changes in the commit)."""
from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GRID = ROOT / "results" / "free_hinge"
LIST = ROOT / "results" / "free_hinge_outputs.sha256"


def checksums(folder: Path) -> dict[str, str]:
    return {f"./{p.relative_to(folder)}": hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--update", action="store_true", help="rewrite the checksum list")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "analysis", str(GRID), "--out", str(out)], cwd=ROOT, check=True,
                       env={**os.environ, "SOURCE_DATE_EPOCH": "0"}, stdout=subprocess.DEVNULL)
        print(f"python -m analysis {GRID.relative_to(ROOT)}: {time.perf_counter() - t0:.1f} s wall")
        now = checksums(out)
    if args.update:
        LIST.write_text("".join(f"{h}  {name}\n" for name, h in now.items()))
        print(f"wrote {LIST.relative_to(ROOT)} ({len(now)} files)")
        return 0
    before = {name.strip(): h for h, name in (line.split(None, 1) for line in LIST.read_text().splitlines())}
    differ = [n for n in before if n in now and now[n] != before[n]]
    missing = [n for n in before if n not in now]
    new = [n for n in now if n not in before]
    for label, names in (("differs", differ), ("missing", missing), ("new", new)):
        for name in names:
            print(f"{label}: {name}")
    print(f"{len(now)} files: {len(differ)} differ, {len(missing)} missing, {len(new)} new")
    return 1 if differ or missing or new else 0


if __name__ == "__main__":
    sys.exit(main())
