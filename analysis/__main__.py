"""python -m analysis PATH... [--out DIR] [--window N] [--band std|minmax] ..."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis",
                                description="Tables and figures from cpg_lab run folders "
                                            "(single runs, Hydra sweep folders, or a mixture).")
    p.add_argument("paths", nargs="+", help="run folders or folders holding them")
    p.add_argument("--out", help="output folder (default: FIRST_PATH/figures)")
    p.add_argument("--window", type=int, default=50, help="moving-average window, trials (50)")
    p.add_argument("--band", choices=("std", "minmax"), default="std",
                   help="band over seeds around the mean curve (std)")
    p.add_argument("--pick", default="median",
                   help="run shown in rollout figures per CPG: median, best or a seed (median)")
    p.add_argument("--formats", default="png,pdf", help="figure formats (png,pdf)")
    p.add_argument("--details", choices=("all", "paper", "none"), default="all",
                   help="per-object figures (contacts, fingertips, joints, gates): every object, "
                        "only the paper's figures' objects, or none (all)")
    p.add_argument("--no-details", action="store_true", help="the same as --details none")
    a = p.parse_args(argv)

    from . import NoRunsError, draw_all, load_runs

    try:
        runs = load_runs(a.paths)
    except NoRunsError as e:
        print(f"analysis: {e}", file=sys.stderr)
        return 2
    pick = int(a.pick) if a.pick.lstrip("-").isdigit() else a.pick
    out = Path(a.out) if a.out else Path(a.paths[0]) / "figures"
    draw_all(runs, out, window=a.window, band=a.band, formats=tuple(a.formats.split(",")),
             pick=pick, details="none" if a.no_details else a.details)
    return 0


if __name__ == "__main__":
    sys.exit(main())
