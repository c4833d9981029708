"""The calibration of docs/calibration.md: the hinge's friction and the reward's unit, chosen by its
criteria from the finger probe (random index rhythms, the thumb parked, no learner).

    python scripts/calibrate.py [--hands icub dlr] [--samples 150] [--out outputs/calibration]
    python scripts/calibrate.py --hands icub --frictions 0.01 0.03        # a part (another process, say)
    python scripts/calibrate.py --set physics=mujoco                      # on MuJoCo: outputs/calibration_mujoco
    python scripts/calibrate.py --report results/calibration     # criteria from saved trials
    python scripts/calibrate.py --report results/calibration_mujoco --against results/calibration

Writes trials_<hands>[_<frictions>].csv, a cell at a time (one row per trial: friction, hand, object, rhythm, |rotation|, coast share,
contact shares, engine) and prints the criteria per friction value and the choice they make. `--set`
takes config overrides as run.py does (`physics=mujoco` for the other engine), but not the hand, the
object or the hinge friction: those are the protocol's cells and ladder. A file goes on only under the
overrides it was begun with, and a report reads one engine's trials; `--against` adds the rotations
of another folder's same rhythms beside them. Same seed, same numbers. Bad input: one line, exit 2.
"""
from __future__ import annotations

import argparse
import importlib.util
import math
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cpg_lab.config.compose import check_command_keys, compose_config  # noqa: E402
from cpg_lab.config.errors import ConfigError  # noqa: E402
from cpg_lab.sim.engines import check_physics  # noqa: E402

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
PROTOCOL_KEYS = {"hand": "--hands", "object": "the nine objects", "object.hinge_friction": "--frictions"}
RHYTHM = ["friction", "hand", "object", "sample"]  # a trial's identity: the same rhythm on any engine


def engine_of(overrides) -> str:
    """The engine the overrides compose to, once they are overrides run.py would take and leave the
    protocol's keys alone (ConfigError, one line, otherwise)."""
    for o in overrides:
        key = o.partition("=")[0].lstrip("+~")
        if key in PROTOCOL_KEYS:
            raise ConfigError(f"--set {o}: {key} is the protocol's, set by {PROTOCOL_KEYS[key]}")
    check_command_keys(list(overrides))
    try:
        cfg = compose_config(overrides)
    except Exception as err:  # noqa: BLE001 - Hydra's message on one line, up to its search path
        message = " ".join(str(err).split("Config search path")[0].split())
        raise ConfigError(f"--set {' '.join(overrides)}: {message}") from None
    return check_physics(cfg)


def engines(trials: pd.DataFrame) -> list[str]:
    """The engines of the trials (files written before the engine column were PyBullet's)."""
    return sorted(trials["engine"].fillna("pybullet").unique()) if "engine" in trials else ["pybullet"]


def run(hands, frictions, samples: int, seed: int, out: Path, overrides=()) -> pd.DataFrame:
    """Every cell at every friction under `overrides`; each cell's trials appended to `out` as it
    finishes, so that a stopped calibration keeps what it did and the same command goes on from there
    (a cell's numbers do not depend on the others')."""
    frames = [pd.read_csv(out)] if out.exists() else []
    done = set(map(tuple, frames[0][["friction", "hand", "object"]].drop_duplicates().values)) if frames else set()
    if frames:
        made = {o.rpartition("object.hinge_friction=")[0].strip() for o in frames[0]["overrides"].fillna("")}
        if made != {" ".join(overrides)}:
            raise ConfigError(f"{out} was begun with --set {' '.join(sorted(made)) or '(none)'}, not "
                              f"{' '.join(overrides) or '(none)'}: give another --out")
    for friction in frictions:
        for hand in hands:
            for obj in OBJECTS:
                if (friction, hand, obj) in done:  # a cell an earlier, stopped calibration finished
                    continue
                df = finger_probe.probe(hand, obj, samples, top=0, added=0, seed=seed,
                                        overrides=[*overrides, f"object.hinge_friction={friction}"],
                                        conditions=("index",))
                frames.append(df.assign(friction=friction))
                columns = list(frames[0].columns)  # an appended cell keeps the file's columns
                frames[-1].reindex(columns=columns).to_csv(out, mode="a", header=len(frames) == 1, index=False,
                                                           float_format="%.6g")
                print(f"friction {friction:g} {hand} {obj}: best {df.rotation.max():.2f} rad"
                      f" ({df.engine.iloc[0]})", file=sys.stderr)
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


def paired(trials: pd.DataFrame, other: pd.DataFrame) -> pd.DataFrame:
    """Per friction, the same rhythms on two engines: how many turn the object a quarter turn on each,
    and the median ratio of their rotations (of the rhythms that turn it a quarter turn on both)."""
    both = trials.merge(other, on=RHYTHM, suffixes=("", "_other"))
    rows = []
    for friction, g in both.groupby("friction"):
        turn, turn_other = g.rotation >= QUARTER_TURN, g.rotation_other >= QUARTER_TURN
        ratio = (g.rotation / g.rotation_other)[turn & turn_other]
        rows.append({"friction": friction, "rhythms": len(g), "turning": int(turn.sum()),
                     "turning_other": int(turn_other.sum()), "median_ratio": ratio.median()})
    return pd.DataFrame(rows)


def report(trials: pd.DataFrame, other: pd.DataFrame | None = None) -> str:
    """The criteria per friction, the choice, the units; with `other` (another engine's trials of the
    same rhythms) their paired rotations."""
    [engine] = engines(trials)
    cells = criteria(trials)
    per = cells.groupby("friction").agg(cells_H1=("H1", "sum"), cells_H2=("H2", "sum"),
                                        least_best_rotation=("best_rotation", "min"),
                                        worst_median_coast=("median_coast", "max"))
    friction, why = choose(cells)
    units = reward_unit(trials, friction)
    unit = units.loc[units.log_ratio.idxmin(), "unit"] if units.log_ratio.notna().any() else \
        f"not chosen: no trials of the calibration cell {'/'.join(CALIBRATION_CELL)} here"
    lines = [f"{len(trials)} index-rhythm trials on {engine}, {cells[['hand', 'object']].drop_duplicates().shape[0]} cells",
             "", per.round(3).to_string(), "",
             cells[cells.friction == friction].round(3).to_string(index=False), "",
             f"friction {friction:g} N·m ({why})", "", units.round(3).to_string(index=False), "",
             f"reward unit {unit} (the calibration cell {'/'.join(CALIBRATION_CELL)}, target {PAPER_SCALE:.2f})",
             "(a choice needs every cell of both hands: the rule is over all 18)"]
    if other is not None:
        lines += ["", f"the same rhythms on {' '.join(engines(other))} (no criterion): rhythms turning the "
                  f"object a quarter turn here and there, median rotation here / there",
                  paired(trials, other).round(3).to_string(index=False)]
    return "\n".join(lines)


def read_trials(folder: Path) -> pd.DataFrame:
    """A folder's trials_*.csv, of one engine (ConfigError, one line, otherwise)."""
    files = sorted(folder.glob("trials_*.csv"))
    if not files:
        raise ConfigError(f"{folder}: no trials_*.csv here (scripts/calibrate.py --out writes them)")
    trials = pd.concat([pd.read_csv(f) for f in files], ignore_index=True)
    if len(engines(trials)) > 1:
        raise ConfigError(f"{folder}: trials of {' and '.join(engines(trials))} together; a report reads one engine's")
    return trials


class OneLineParser(argparse.ArgumentParser):
    def error(self, message):  # argparse's usage and error: one line, exit 2
        self.exit(2, f"calibrate: {message} (--help)\n")


def main(argv=None) -> int:
    ap = OneLineParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hands", nargs="+", default=["icub", "dlr"], choices=["icub", "dlr"])
    ap.add_argument("--frictions", nargs="+", type=float, default=list(FRICTIONS))
    ap.add_argument("--samples", type=int, default=150)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="config overrides (as run.py's)")
    ap.add_argument("--out", type=Path, help="default outputs/calibration, outputs/calibration_<engine> off PyBullet")
    ap.add_argument("--report", type=Path, help="a folder of trials_*.csv: print the criteria, run nothing")
    ap.add_argument("--against", type=Path, help="with --report: another folder's trials of the same rhythms")
    a = ap.parse_args(argv)
    try:
        if a.report:
            text = report(read_trials(a.report), read_trials(a.against) if a.against else None)
        elif a.against:
            raise ConfigError("--against goes with --report")
        else:
            if a.samples < 1 or min(a.frictions) < 0:
                raise ConfigError(f"--samples {a.samples} --frictions {' '.join(map(str, a.frictions))}: "
                                  "at least one sample, no friction below 0")
            engine = engine_of(a.set)
            out_dir = a.out or ROOT / "outputs" / ("calibration" if engine == "pybullet" else f"calibration_{engine}")
            out_dir.mkdir(parents=True, exist_ok=True)
            name = "_".join(a.hands) + ("" if a.frictions == list(FRICTIONS) else "_" + "_".join(f"{f:g}" for f in a.frictions))
            text = report(run(a.hands, a.frictions, a.samples, a.seed, out_dir / f"trials_{name}.csv", a.set))
    except ConfigError as err:
        print(f"calibrate: {err}", file=sys.stderr)
        return 2
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
