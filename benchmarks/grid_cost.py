"""What a finished sweep cost: per experiment × hand, runs, core-hours, seconds per run, and the wall
time on N cores — from the runs' own result.json (``wall_time_s``: the run's time in its trial loop,
summed over resumes), so it also reads the small reference copies committed under results/.

    python benchmarks/grid_cost.py results/paper_grid_rad [--cores 2] [--seeds 5]

The wall time on N cores is the core-hours / N: what the sweep takes with N jobs in parallel and
nothing else on the machine (the runs' times were measured with both cores busy).

With ``--seeds K`` it also prints what an unfinished sweep has left: every (object, CPG) cell seen for
an experiment is to reach seeds 0..K-1, and each missing run is costed at its own cell's mean run so
far (the cells differ by up to 4x: a large object's contacts cost more than a small one's). With
``--experiments`` too, the cells of an experiment's sweep that have no run yet are counted as well, each
run at the experiment's mean run so far.

With ``--seeds K --markdown ENGINE`` it prints instead the row docs/reproduction.md's status table
holds for the sweep (runs finished of all, seeds complete, core-hours, one run's median and range, wall
time), which tests/test_docs.py checks against the committed runs. A sweep begun on one hand only
counts its cells from the experiments' own sweeps (``--experiments paper_dlr paper_icub``): the cells
each experiment's file gives its sweeper (objects × CPGs, on the hand it chooses), not those seen.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cpg_lab.app.outputs import RESULT  # noqa: E402


def run_costs(paths) -> pd.DataFrame:
    rows = []
    for base in map(Path, paths):
        for f in sorted(base.rglob(RESULT)):
            r = json.loads(f.read_text())
            rows.append({"experiment": f.parent.parent.name, "hand": r.get("hand"), "object": r.get("object"),
                         "cpg": r.get("cpg"), "seed": r.get("seed"), "trials": r.get("trials"),
                         "wall_s": r.get("wall_time_s")})
    return pd.DataFrame(rows)


def remaining(costs: pd.DataFrame, seeds: int, sweeps: dict[str, tuple[str, int]] | None = None) -> pd.DataFrame:
    """Per experiment × hand: the runs missing for every seen (object, CPG) cell to have seeds
    0..seeds-1, and their core-seconds at each cell's mean run so far; with ``sweeps`` (planned_sweeps),
    also each planned cell with no run yet, at seeds × the experiment's mean run."""
    rows = []
    for (exp, hand), g in costs.groupby(["experiment", "hand"]):
        left, cost = 0, 0.0
        cells = g.groupby(["object", "cpg"])
        for _, cell in cells:
            missing = len(set(range(seeds)) - set(cell["seed"].astype(int)))
            left += missing
            cost += missing * cell["wall_s"].mean()
        unseen = max(sweeps[exp][1] - len(cells), 0) if sweeps and exp in sweeps else 0
        left += unseen * seeds
        cost += unseen * seeds * g["wall_s"].mean()
        rows.append({"experiment": exp, "hand": hand, "runs_left": left, "core_s_left": cost})
    return pd.DataFrame(rows)


SHORT_HAND = {"dlr": "DLR", "icub": "iCub"}


def _seed_span(seeds: list[int]) -> str:
    return f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}–{seeds[-1]}"


def planned_sweeps(experiments) -> dict[str, tuple[str, int]]:
    """{name: (hand, (object, CPG) cells)} of the sweeps of conf/experiment/<name>.yaml, as Hydra
    composes them (`+experiment=<name>`); a name with no file is a one-line error."""
    from hydra import compose, initialize_config_dir
    from cpg_lab.config.schema import register_configs

    sweeps: dict[str, tuple[str, int]] = {}
    register_configs()
    for name in experiments:
        if not (ROOT / "conf" / "experiment" / f"{name}.yaml").is_file():
            raise ValueError(f"grid_cost: --experiments {name}: no conf/experiment/{name}.yaml")
        with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
            cfg = compose("config", overrides=[f"+experiment={name}"], return_hydra_config=True)
        params = cfg.hydra.sweeper.params
        sweeps[name] = (cfg.hand.name, len(str(params.object).split(",")) * len(str(params.cpg).split(",")))
    return sweeps


def cells_per_hand(sweeps: dict[str, tuple[str, int]]) -> dict[str, int]:
    """{hand: (object, CPG) cells} of planned_sweeps' experiments, summed per hand."""
    cells: dict[str, int] = {}
    for hand, n in sweeps.values():
        cells[hand] = cells.get(hand, 0) + n
    return cells


def planned_cells(experiments) -> dict[str, int]:
    """{hand: (object, CPG) cells} of the experiments' sweeps."""
    return cells_per_hand(planned_sweeps(experiments))


def seeds_complete(costs: pd.DataFrame, seeds: int, planned: dict[str, int] | None = None) -> str:
    """Which of seeds 0..seeds-1 every hand has on every (object, CPG) cell seen for it (or planned for
    it: planned_cells), and, for the seeds after those, how far each hand is: '0–1 (seed 2: DLR
    complete, iCub 8)', '0–4 (complete)'."""
    seen = {h: len(costs[costs["hand"] == h].groupby(["object", "cpg"])) for h in costs["hand"].unique()}
    cells = planned or seen
    hands = sorted(cells)
    done = {(h, s): int(((costs["hand"] == h) & (costs["seed"].astype(int) == s)).sum())
            for h in hands for s in range(seeds)}
    common = next((s for s in range(seeds) if any(done[h, s] < cells[h] for h in hands)), seeds)
    head = _seed_span(list(range(common))) if common else "none"
    if common == seeds:
        return f"{head} (complete)"
    partial = [f"seed {s}: " + ", ".join(f"{SHORT_HAND.get(h, h)} "
                                        + ("complete" if done[h, s] == cells[h] else str(done[h, s]))
                                        for h in hands)
               for s in range(common, seeds) if any(done[h, s] for h in hands)]
    return head + (f" ({'; '.join(partial)})" if partial else "")


def status_row(costs: pd.DataFrame, seeds: int, engine: str, cores: int = 2,
               planned: dict[str, int] | None = None) -> str:
    """docs/reproduction.md's status row of one engine's sweep (of the planned cells, where given)."""
    by_hand = sorted(costs.groupby("hand"), key=lambda kv: SHORT_HAND.get(kv[0], kv[0]))
    total = (sum(planned.values()) if planned else sum(len(g.groupby(["object", "cpg"])) for _, g in by_hand)) * seeds
    w = costs["wall_s"].to_numpy(dtype=float)
    hours = ", ".join(f"{SHORT_HAND.get(h, h)} {g['wall_s'].sum() / 3600:.2f}" for h, g in by_hand)
    runs = ", ".join(f"{SHORT_HAND.get(h, h)} {np.median(g['wall_s']):.0f} s "
                     f"({g['wall_s'].min():.0f}–{g['wall_s'].max():.0f})" for h, g in by_hand)
    return (f"| {engine} | {len(w)} of {total} | {seeds_complete(costs, seeds, planned)} | {w.sum() / 3600:.2f} "
            f"({hours}) | {runs} | {w.sum() / 3600 / cores:.2f} h |")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("paths", nargs="+")
    p.add_argument("--cores", type=int, default=2)
    p.add_argument("--seeds", type=int, default=None, help="also print what is left for seeds 0..K-1 on every cell")
    p.add_argument("--markdown", metavar="ENGINE", default=None,
                   help="print only docs/reproduction.md's status row, labelled ENGINE (needs --seeds)")
    p.add_argument("--experiments", nargs="+", metavar="NAME", default=None,
                   help="count the cells of these experiments' sweeps, not only those with a run")
    a = p.parse_args()
    if a.seeds is not None and a.seeds < 1:
        print(f"grid_cost: --seeds {a.seeds}: give a number of seeds of at least 1", file=sys.stderr)
        return 2
    if a.markdown is not None and a.seeds is None:
        print("grid_cost: --markdown needs --seeds K, the seeds the sweep is to reach", file=sys.stderr)
        return 2
    c = run_costs(a.paths)
    if c.empty:
        print(f"grid_cost: no {RESULT} under {' '.join(a.paths)}", file=sys.stderr)
        return 2
    c = c.dropna(subset=["wall_s"])
    try:
        sweeps = planned_sweeps(a.experiments) if a.experiments else None
    except ValueError as e:
        print(e, file=sys.stderr)
        return 2
    if a.markdown is not None:
        planned = cells_per_hand(sweeps) if sweeps else None
        print(status_row(c, a.seeds, a.markdown, a.cores, planned))
        return 0
    e = max(22, c["experiment"].str.len().max() + 2)   # the experiment column fits its longest name
    print(f"{'experiment':<{e}}{'hand':<6}{'seeds':<8}{'runs':>5}{'core-h':>8}{'min s':>7}{'median s':>9}"
          f"{'max s':>7}{f'wall h on {a.cores}':>13}")
    for (exp, hand), g in list(c.groupby(["experiment", "hand"])) + [(("all", ""), c)]:
        w = g["wall_s"].to_numpy(dtype=float)
        seeds = ",".join(str(s) for s in sorted(g["seed"].unique()))
        print(f"{exp:<{e}}{hand:<6}{seeds:<8}{len(w):>5}{w.sum() / 3600:>8.2f}{w.min():>7.0f}"
              f"{np.median(w):>9.0f}{w.max():>7.0f}{w.sum() / 3600 / a.cores:>13.2f}")
    if a.seeds is not None:
        r = remaining(c, a.seeds, sweeps)
        total = {"experiment": "all", "hand": "", "runs_left": r["runs_left"].sum(),
                 "core_s_left": r["core_s_left"].sum()}
        cells = "planned" if sweeps else "seen"
        print(f"\nleft for seeds 0-{a.seeds - 1} on every cell {cells} (each run at its cell's mean so far):")
        print(f"{'experiment':<{e}}{'hand':<6}{'runs left':>10}{'core-h':>8}{f'wall h on {a.cores}':>13}")
        for row in pd.concat([r, pd.DataFrame([total])], ignore_index=True).itertuples():
            print(f"{row.experiment:<{e}}{row.hand:<6}{row.runs_left:>10}{row.core_s_left / 3600:>8.2f}"
                  f"{row.core_s_left / 3600 / a.cores:>13.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
