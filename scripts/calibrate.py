"""The calibration of docs/calibration.md: the hinge's friction and the reward's unit, chosen by its
criteria from the finger probe (random index rhythms, the thumb parked, no learner).

    python scripts/calibrate.py [--hands icub dlr] [--samples 150] [--out outputs/calibration]
    python scripts/calibrate.py --hands icub --frictions 0.01 0.03        # a part (another process, say)
    python scripts/calibrate.py --report analysis/reference/calibration     # criteria from saved trials

Writes trials_<hands>[_<frictions>].csv, a cell at a time (one row per trial: friction, hand, object, rhythm, |rotation|, coast share,
contact shares) and prints the criteria per friction value and the choice they make. Same seed, same
numbers.
"""
from __future__ import annotations

import argparse
import importlib.util
import math
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("finger_probe", ROOT / "scripts" / "finger_probe.py")
finger_probe = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(finger_probe)

FRICTIONS = (0.0, 1e-3, 3e-3, 1e-2, 3e-2)  # N·m (docs/calibration.md, the values tried)
OBJECTS = tuple(f"{shape}_{size}" for shape in ("sphere", "cylinder", "cube") for size in ("small", "medium", "large"))
QUARTER_TURN = math.pi / 2  # H1: the best index rhythm turns each object at least this far
MAX_COAST = 0.5  # H2: median coast share of the turning rhythms at most this
# R: the reward units (task.reward_unit) as divisors of the rotation, the calibration cell and its target.
UNITS = {"rad": 1.0, "turn": 2 * math.pi, "rad_per_s": 3.0}
CALIBRATION_CELL = ("icub", "sphere_small")
PAPER_SCALE = math.sqrt(3.98 * 5.68)  # geometric middle of the paper's end-of-learning rewards on that cell


def run(hands, frictions, samples: int, seed: int, out: Path) -> pd.DataFrame:
    """Every cell at every friction; each cell's trials appended to `out` as it finishes, so that a
    stopped calibration keeps what it did and the same command goes on from there (a cell's numbers do
    not depend on the others')."""
    frames = [pd.read_csv(out)] if out.exists() else []
    done = set(map(tuple, frames[0][["friction", "hand", "object"]].drop_duplicates().values)) if frames else set()
    for friction in frictions:
        for hand in hands:
            for obj in OBJECTS:
                if (friction, hand, obj) in done:  # a cell an earlier, stopped calibration finished
                    continue
                df = finger_probe.probe(hand, obj, samples, top=0, added=0, seed=seed,
                                        overrides=[f"object.hinge_friction={friction}"], conditions=("index",))
                frames.append(df.assign(friction=friction))
                frames[-1].to_csv(out, mode="a", header=not out.exists(), index=False, float_format="%.6g")
                print(f"friction {friction:g} {hand} {obj}: best {df.rotation.max():.2f} rad", file=sys.stderr)
    return pd.concat(frames, ignore_index=True)


def criteria(trials: pd.DataFrame) -> pd.DataFrame:
    """Per friction and cell: H1's best rotation, H2's median coast share of the turning rhythms."""
    rows = []
    for (friction, hand, obj), g in trials.groupby(["friction", "hand", "object"], sort=False):
        turning = g[g.rotation >= QUARTER_TURN]
        rows.append({"friction": friction, "hand": hand, "object": obj, "best_rotation": g.rotation.max(),
                     "turning": len(turning), "median_coast": turning.coast.median() if len(turning) else math.nan})
    cells = pd.DataFrame(rows)
    cells["H1"] = cells.best_rotation >= QUARTER_TURN
    cells["H2"] = cells.median_coast <= MAX_COAST
    return cells


def choose(cells: pd.DataFrame) -> tuple[float, str]:
    """The smallest friction meeting H2 and H1 on every cell; else H1's best on coast (and say so)."""
    per = cells.groupby("friction").agg(H1=("H1", "all"), H2=("H2", "all"), worst_coast=("median_coast", "max"))
    both = per[per.H1 & per.H2]
    if len(both):
        return float(both.index.min()), "meets H1 and H2 on every cell"
    h1 = per[per.H1].worst_coast.dropna()
    if len(h1):
        return float(h1.idxmin()), "no value meets H2 on every cell: the H1 value with the least coast"
    turning = per.worst_coast.dropna()
    if len(turning):
        return float(turning.idxmin()), "no value meets H1 on every cell: the least coast"
    return math.nan, "no rhythm turned any object a quarter turn: nothing to choose"


def reward_unit(trials: pd.DataFrame, friction: float) -> pd.DataFrame:
    hand, obj = CALIBRATION_CELL
    best = trials[(trials.friction == friction) & (trials.hand == hand) & (trials.object == obj)].rotation.max()
    return pd.DataFrame([{"unit": u, "best_reward": best / d, "log_ratio": abs(math.log(best / d / PAPER_SCALE))}
                         for u, d in UNITS.items()])


def report(trials: pd.DataFrame) -> str:
    cells = criteria(trials)
    per = cells.groupby("friction").agg(cells_H1=("H1", "sum"), cells_H2=("H2", "sum"),
                                        least_best_rotation=("best_rotation", "min"),
                                        worst_median_coast=("median_coast", "max"))
    friction, why = choose(cells)
    units = reward_unit(trials, friction)
    unit = units.loc[units.log_ratio.idxmin(), "unit"] if units.log_ratio.notna().any() else \
        f"not chosen: no trials of the calibration cell {'/'.join(CALIBRATION_CELL)} here"
    lines = [f"{len(trials)} index-rhythm trials, {cells[['hand', 'object']].drop_duplicates().shape[0]} cells",
             "", per.round(3).to_string(), "",
             cells[cells.friction == friction].round(3).to_string(index=False), "",
             f"friction {friction:g} N·m ({why})", "", units.round(3).to_string(index=False), "",
             f"reward unit {unit} (the calibration cell {'/'.join(CALIBRATION_CELL)}, target {PAPER_SCALE:.2f})",
             "(a choice needs every cell of both hands: the rule is over all 18)"]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hands", nargs="+", default=["icub", "dlr"])
    ap.add_argument("--frictions", nargs="+", type=float, default=list(FRICTIONS))
    ap.add_argument("--samples", type=int, default=150)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "outputs" / "calibration")
    ap.add_argument("--report", type=Path, help="a folder of trials_*.csv: print the criteria, run nothing")
    a = ap.parse_args(argv)
    if a.report:
        trials = pd.concat([pd.read_csv(f) for f in sorted(a.report.glob("trials_*.csv"))], ignore_index=True)
    else:
        a.out.mkdir(parents=True, exist_ok=True)
        name = "_".join(a.hands) + ("" if a.frictions == list(FRICTIONS) else "_" + "_".join(f"{f:g}" for f in a.frictions))
        out = a.out / f"trials_{name}.csv"
        trials = run(a.hands, a.frictions, a.samples, a.seed, out)
    print(report(trials))
    return 0


if __name__ == "__main__":
    sys.exit(main())
