"""python -m analysis.falls [ROOT ...] [--window 50] [--csv FILE]: the runs that fell, counted over every run
folder under the ROOTs (default: the committed ones, results/), per experiment.

A run fell when its final reward ended below a tenth of the peak of its moving average
(learning_speed.fall: ``FELL_FRACTION`` of the peak of the ``--window``-trial moving average). An
experiment is a folder directly under ROOT (results/README.md names them); each is read on
its own, so a run committed in two of them counts in both, and once in the total (runs with the same
numbers: loading.same_numbers_key). Only finished runs on one object can fall (``counted``); the others
— unfinished, or trained across objects — are listed as ``not_counted``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from .learning_speed import FELL_FRACTION, run_speed_table
from .loading import NoRunsError, load_runs, same_numbers_key
from .markdown import table as markdown_table

_REPO = Path(__file__).resolve().parents[1]
ROOTS = (_REPO / "results",)  # where runs are committed (results/README.md)
COLUMNS = ["experiment", "runs", "counted", "not_counted", "fell", "fallen"]
TOTAL = "all (each run once)"


def fall_counts(per_run: dict[str, pd.DataFrame], loaded: dict[str, int]) -> pd.DataFrame:
    """Per experiment of ``per_run`` (experiment → run_speed_table with an ``identity`` column, its
    same-numbers key): runs loaded (``loaded``), counted, fell and which ("hand object CPG seed s", with
    the trial it fell at); then the total over distinct identities."""
    rows = []
    for name, t in per_run.items():
        fell = t[t["fell_at"].notna()]
        rows.append({"experiment": name, "runs": loaded[name], "counted": len(t), "not_counted": loaded[name] - len(t),
                     "fell": len(fell), "fallen": "; ".join(f"{r.hand} {r.object} {r.cpg} seed {r.seed} (trial "
                                                            f"{r.fell_at:.0f})" for r in fell.itertuples())})
    if rows:
        every = pd.concat([t.assign(_e=name) for name, t in per_run.items()], ignore_index=True)
        unique = every.drop_duplicates("identity")
        copies = len(every) - len(unique)
        rows.append({"experiment": TOTAL, "runs": sum(loaded.values()) - copies, "counted": len(unique),
                     "not_counted": sum(loaded.values()) - len(every), "fell": int(unique["fell_at"].notna().sum()),
                     "fallen": f"{copies} run(s) in two experiments counted once" if copies else ""})
    return pd.DataFrame(rows, columns=COLUMNS)


def experiment_speed_tables(roots, window: int = 50) -> tuple[dict[str, pd.DataFrame], dict[str, int]]:
    """(experiment → its run_speed_table with ``identity``, experiment → runs loaded) of every folder
    directly under a root (one root or several) holding run folders, in name order."""
    roots = [Path(roots)] if isinstance(roots, (str, Path)) else [Path(r) for r in roots]
    per_run, loaded = {}, {}
    for d in sorted((p for r in roots for p in r.iterdir() if p.is_dir()), key=lambda p: p.name):
        if d.name in loaded:
            raise ValueError(f"two experiments named {d.name!r} under {', '.join(map(str, roots))}")
        try:
            runs = load_runs(d, quiet=True)
        except NoRunsError:
            continue
        t = run_speed_table(runs, window)
        ident = {r.run: same_numbers_key(Path(r.path)) or r.path for r in runs.runs.itertuples()}
        per_run[d.name] = (t.assign(identity=t["run"].map(ident)) if len(t)
                           else pd.DataFrame(columns=["run", "hand", "object", "cpg", "seed", "fell_at", "identity"]))
        loaded[d.name] = len(runs.runs)
    return per_run, loaded


def to_markdown(counts: pd.DataFrame, window: int) -> str:
    lines = markdown_table(["experiment", "fell", "of runs counted", "runs not counted", "which"],
                           ([r.experiment, r.fell, r.counted, r.not_counted, r.fallen] for r in counts.itertuples()))
    lines += ["", f"Fell: final reward below {FELL_FRACTION:.0%} of the peak of the {window}-trial moving average. "
                  "Not counted: unfinished runs and runs trained across objects."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis.falls", description=__doc__.splitlines()[0])
    p.add_argument("roots", nargs="*", help="folders whose sub-folders are the experiments (default: "
                   "results/)")
    p.add_argument("--window", type=int, default=50, help="moving-average window, trials (50)")
    p.add_argument("--csv", help="also write the counts to this CSV file")
    a = p.parse_args(argv)
    roots = a.roots or [str(r) for r in ROOTS if r.is_dir()]
    for root in roots:
        if not Path(root).is_dir():
            print(f"analysis.falls: {root}: no such folder", file=sys.stderr)
            return 2
    try:
        per_run, loaded = experiment_speed_tables(roots, a.window)
    except ValueError as err:
        print(f"analysis.falls: {err}", file=sys.stderr)
        return 2
    if not per_run:
        print(f"analysis.falls: no run folders under {' '.join(roots)}", file=sys.stderr)
        return 2
    counts = fall_counts(per_run, loaded)
    print(to_markdown(counts, a.window), end="")
    if a.csv:
        counts.to_csv(a.csv, index=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
