"""The CPG learners beside PPO at the joint level, read as docs/baselines.md fixed before the runs: per
learner and cell the reward against trials of experience (bins of 25 trials, the mean over seeds with
the seeds' range), the final reward (each run's result.json: the mean of its last 5% of trials) with a
95% t interval over the seeds, and per cell whether PPO is below the best CPG learner.

    python -m analysis.baselines ROOT... [--out DIR]      # baselines.csv, baselines.md, baselines_curves.csv, .png

ROOTs hold run folders (the actor-critic's and CMA-ES's, read by analysis.loading) and PPO folders
(cpg_lab/baselines/ppo.py: trials.parquet and a result.json whose learner is "ppo").
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from cpg_lab.names import cpg_label, hand_label
from cpg_lab.records import RESULT, REWARD, TRIAL, read_trials

from .markdown import table as markdown_table
from .statistics import contrast

ENGINE = "mujoco"
SEEDS = (0, 1, 2)
CELLS = (("icub", "sphere_small"), ("icub", "cube_large"), ("dlr", "sphere_small"), ("dlr", "cube_large"))
BIN = 25                               # trials a point of the curves stands for (the grids' copies' rows)
PPO = "PPO (joints)"
LEARNERS = ("actor-critic CPG-H", "actor-critic CPG-C", "CMA-ES CPG-C", PPO)   # the figure's order
COLUMNS = ["hand", "object", "learner", "n_seeds", "seeds", "finals", "mean", "ci_lo", "ci_hi"]


def learner_label(learner: str, cpg: str | None) -> str:
    name = {"actor_critic": "actor-critic", "cma_es": "CMA-ES"}.get(str(learner), str(learner))
    return f"{name} {cpg_label(cpg)}"


def ppo_folders(roots) -> list[Path]:
    """Folders holding a PPO run's result.json (cpg_lab/baselines/ppo.py) under the roots."""
    found = []
    for root in roots:
        for res in sorted(Path(root).rglob(RESULT)):
            try:
                if json.loads(res.read_text()).get("learner") == "ppo":
                    found.append(res.parent)
            except (OSError, ValueError):
                continue
    return found


def _override(overrides, key: str, default=None):
    for o in overrides:
        k, _, v = str(o).partition("=")
        if k == key:
            return v
    return default


def ppo_runs(roots) -> pd.DataFrame:
    """One row per finished PPO run: hand, object, engine, seed, final_reward, its trials and folder."""
    rows = []
    for folder in ppo_folders(roots):
        res = json.loads((folder / RESULT).read_text())
        ov = res.get("overrides", [])
        rows.append({"learner": PPO, "hand": _override(ov, "hand", "icub"), "object": _override(ov, "object", "sphere_small"),
                     "engine": _override(ov, "physics", "pybullet"), "seed": int(res["seed"]),
                     "final_reward": float(res["final_reward"]), "trials": int(res["trials"]), "path": str(folder)})
    return pd.DataFrame(rows, columns=["learner", "hand", "object", "engine", "seed", "final_reward", "trials", "path"])


def cpg_runs(runs) -> pd.DataFrame:
    """The finished runs of analysis.loading's Runs, in the same columns as ppo_runs."""
    r = runs.runs[runs.runs["finished"]]
    return pd.DataFrame({"learner": [learner_label(a, c) for a, c in zip(r["learner"], r["cpg"])],
                         "hand": r["hand"].astype(str).values, "object": r["object"].astype(str).values,
                         "engine": r["engine"].astype(str).values, "seed": r["seed"].astype(int).values,
                         "final_reward": r["final_reward"].astype(float).values,
                         "trials": r["n_trials"].astype(int).values, "path": r["path"].values})


def compared(table: pd.DataFrame) -> pd.DataFrame:
    """The protocol's runs only: MuJoCo, its four cells, seeds 0–2, the learners it names."""
    cells = set(CELLS)
    keep = (table["engine"] == ENGINE) & table["seed"].isin(SEEDS) & table["learner"].isin(LEARNERS)
    keep &= np.array([(h, o) in cells for h, o in zip(table["hand"], table["object"])], dtype=bool)
    return table[keep].reset_index(drop=True)


def interval(values) -> tuple[float, float, float]:
    """(mean, lower, upper): the 95% t interval of the mean over seeds; NaN bounds under 2 seeds."""
    v = np.asarray(values, dtype=float)
    if not len(v):
        return math.nan, math.nan, math.nan
    c = contrast([1.0], [v.mean()], [v.std(ddof=1) if len(v) > 1 else math.nan], [len(v)])   # one group: df n − 1
    return c["mean"], c["ci_lo"], c["ci_hi"]


def final_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Per cell and learner: the seeds, their final rewards, the mean and its 95% t interval."""
    rows = []
    for (hand, obj), cell in runs.groupby(["hand", "object"], sort=False):
        for learner, g in cell.groupby("learner", sort=False):
            g = g.sort_values("seed")
            mean, lo, hi = interval(g["final_reward"])
            rows.append({"hand": hand, "object": obj, "learner": learner, "n_seeds": len(g),
                         "seeds": " ".join(str(s) for s in g["seed"]),
                         "finals": " ".join(f"{v:.4g}" for v in g["final_reward"]),
                         "mean": mean, "ci_lo": lo, "ci_hi": hi})
    out = pd.DataFrame(rows, columns=COLUMNS)
    order = {c: k for k, c in enumerate(CELLS)}
    out["_c"] = [order.get((h, o), len(order)) for h, o in zip(out["hand"], out["object"])]
    out["_l"] = [LEARNERS.index(x) if x in LEARNERS else len(LEARNERS) for x in out["learner"]]
    return out.sort_values(["_c", "_l"]).drop(columns=["_c", "_l"]).reset_index(drop=True)


def cell_verdict(ppo: pd.Series, best: pd.Series) -> str:
    """docs/baselines.md's question on one cell: "below" where PPO's interval ends under the best CPG
    learner's mean, "above" where it starts over it (the same reading turned round), else "undecided"."""
    if ppo["ci_hi"] < best["mean"]:
        return "below"
    if ppo["ci_lo"] > best["mean"]:
        return "above"
    return "undecided"


def verdicts(table: pd.DataFrame) -> tuple[pd.DataFrame, str]:
    """Per cell the best CPG learner (the highest mean), PPO beside it and the cell's answer; and the
    answer over the cells: "holds" (below on every cell of CELLS), "fails" (above on any), else
    "undecided" (a cell without both sides is undecided)."""
    rows = []
    for hand, obj in CELLS:
        cell = table[(table["hand"] == hand) & (table["object"] == obj)]
        ppo, cpgs = cell[cell["learner"] == PPO], cell[cell["learner"] != PPO]
        if ppo.empty or cpgs.empty:
            rows.append({"hand": hand, "object": obj, "best_cpg": None, "best_mean": math.nan,
                         "ppo_mean": math.nan, "ppo_ci_lo": math.nan, "ppo_ci_hi": math.nan, "verdict": "undecided"})
            continue
        best, p = cpgs.loc[cpgs["mean"].idxmax()], ppo.iloc[0]
        rows.append({"hand": hand, "object": obj, "best_cpg": best["learner"], "best_mean": best["mean"],
                     "ppo_mean": p["mean"], "ppo_ci_lo": p["ci_lo"], "ppo_ci_hi": p["ci_hi"],
                     "verdict": cell_verdict(p, best)})
    cells = pd.DataFrame(rows)
    if (cells["verdict"] == "above").any():
        overall = "fails"
    elif (cells["verdict"] == "below").all():
        overall = "holds"
    else:
        overall = "undecided"
    return cells, overall


def binned(trials: pd.DataFrame, width: int = BIN) -> pd.DataFrame:
    """A run's rewards in bins of `width` trials (bin = first trial // width): the mean of its rows there
    — full trials, or a small copy's rows that already stand for `width` trials each."""
    b = (trials[TRIAL].to_numpy() // width) * width
    return trials.assign(bin=b).groupby("bin", sort=True)[REWARD].mean().rename("reward").reset_index()


def curves(runs: pd.DataFrame, width: int = BIN) -> pd.DataFrame:
    """Per cell, learner and bin: the mean over seeds and the seeds' lowest and highest."""
    parts = []
    for _, r in runs.iterrows():
        b = binned(read_trials(Path(r["path"])), width)
        parts.append(b.assign(hand=r["hand"], object=r["object"], learner=r["learner"], seed=r["seed"]))
    if not parts:
        return pd.DataFrame(columns=["hand", "object", "learner", "bin", "mean", "lo", "hi", "n_seeds"])
    allruns = pd.concat(parts, ignore_index=True)
    g = allruns.groupby(["hand", "object", "learner", "bin"], sort=False)["reward"]
    return g.agg(mean="mean", lo="min", hi="max", n_seeds="count").reset_index()


def to_markdown(table: pd.DataFrame, cells: pd.DataFrame, overall: str) -> str:
    fmt = lambda v: "—" if not np.isfinite(v) else f"{v:.3g}"   # noqa: E731
    head = ["hand", "object", "learner", "seeds", "final reward (mean)", "95% t interval", "each seed"]
    rows = [[hand_label(r.hand), r.object, r.learner, str(r.n_seeds), fmt(r.mean),
             f"[{fmt(r.ci_lo)}, {fmt(r.ci_hi)}]", r.finals] for r in table.itertuples()]
    head2 = ["hand", "object", "best CPG learner", "its mean", "PPO [95% interval]", "PPO is"]
    rows2 = [[hand_label(c.hand), c.object, c.best_cpg or "—", fmt(c.best_mean),
              f"{fmt(c.ppo_mean)} [{fmt(c.ppo_ci_lo)}, {fmt(c.ppo_ci_hi)}]", c.verdict] for c in cells.itertuples()]
    n = int((cells["verdict"] == "below").sum())
    seeds = sorted({int(s) for s in table["n_seeds"]}) or [0]
    said = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}–{seeds[-1]}"
    return "\n".join([*markdown_table(head, rows), "", *markdown_table(head2, rows2), "",
                      f"CPGs still beat deep RL here: **{overall}** (PPO below the best CPG learner on {n} of "
                      f"{len(cells)} cells; {said} seeds a learner and cell, MuJoCo, 5000 trials).", ""])


def plot(curve: pd.DataFrame):
    from .figures.common import plt
    fig, axes = plt.subplots(1, len(CELLS), figsize=(4 * len(CELLS), 3.4), sharex=True)
    for ax, (hand, obj) in zip(np.atleast_1d(axes), CELLS):
        cell = curve[(curve["hand"] == hand) & (curve["object"] == obj)]
        for learner in LEARNERS:
            d = cell[cell["learner"] == learner].sort_values("bin")
            if d.empty:
                continue
            x = d["bin"] + BIN / 2
            line, = ax.plot(x, d["mean"], lw=1.3, label=learner)
            ax.fill_between(x, d["lo"], d["hi"], color=line.get_color(), alpha=0.2, lw=0)
        ax.set_title(f"{hand_label(hand)}, {obj.replace('_', ' ')}", fontsize=10)
        ax.set_xlabel("trials of experience")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("reward (mean of seeds; band: range)")
    handles, labels = np.atleast_1d(axes)[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def report(roots, out_dir) -> tuple[pd.DataFrame, str]:
    """Reads the roots, writes baselines.csv, baselines.md, baselines_curves.csv and baselines.png."""
    from .figures.common import save
    from .loading import NoRunsError, load_runs
    try:
        cpg = cpg_runs(load_runs(list(roots), quiet=True))
    except NoRunsError:
        cpg = ppo_runs([])
    runs = compared(pd.concat([cpg, ppo_runs(roots)], ignore_index=True))
    table = final_table(runs)
    cells, overall = verdicts(table)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "baselines.csv", index=False, float_format="%.6g")
    (out / "baselines.md").write_text(to_markdown(table, cells, overall))
    curve = curves(runs)
    curve.to_csv(out / "baselines_curves.csv", index=False, float_format="%.6g")
    save(plot(curve), out, "baselines", formats=("png",))
    return table, overall


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis.baselines", description=__doc__.splitlines()[0])
    p.add_argument("roots", nargs="+", type=Path)
    p.add_argument("--out", type=Path, default=Path("outputs/baselines_figures"))
    a = p.parse_args(argv)
    missing = [r for r in a.roots if not r.is_dir()]
    if missing:
        print(f"baselines: {missing[0]}: no such folder", file=sys.stderr)
        return 2
    table, overall = report(a.roots, a.out)
    print(f"baselines: {len(table)} learner × cell rows in {a.out}; CPGs still beat deep RL here: {overall}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
