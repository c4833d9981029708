"""Does the faster physics model behave as the full one? CPG-like trials on both, compared as distributions.

    python benchmarks/physics_study.py [--trials 200] [--hands icub dlr] [--out outputs/physics_study]

Contacts are chaotic, so one trial on two models soon diverges and no bit-identity can be asked: the
study runs the same CPG-like trajectories (benchmarks/bench_physics.py's) through the full model
(+experiment=full_physics), through the full model with each simplification alone, through the default
model and through the default model with fewer solver iterations, on three objects per hand, and
compares per-trial measures by the mean of their paired differences with a 95% bootstrap interval:
|rotation| (rad), the fraction of steps the index / the thumb touches, the tracking RMS of each DOF (°,
after the first second), and the peak contact force (N). docs/physics.md states the rule that reads the
table and what it decided. Writes trials.csv (a row per trial and variant) and summary.md to --out.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_physics import trajectories  # noqa: E402
from conftest import compose_config  # noqa: E402
from cpg_lab.model.hand import DOF_SLOTS  # noqa: E402
from cpg_lab.sim.engines import make_simulation  # noqa: E402

OBJECTS = ("sphere_small", "cylinder_medium", "cube_large")
FULL = "+experiment=full_physics"
# Each simplification, by the keys that make it; its value is the default model's (conf/).
CHANGES = {
    "no gravity": ("controller.gravity", "controller.gravity_compensation"),
    "fixed held joints": ("hand.held_as",),
    "capsules": ("hand.collision_shape",),
    "contact filter": ("hand.unreachable_links",),
    "solver iterations": ("physics.pybullet.solver_iterations",),
}
FEWER_ITERATIONS = (10, 5)
MEASURES = ["rotation", "contact_index", "contact_thumb", *[f"rms_{s}" for s in DOF_SLOTS], "peak_force"]
# The smallest difference that counts (docs/physics.md): a share of the full model's mean, or an absolute one.
RELATIVE_RESOLUTION = {"rotation": 0.05, "peak_force": 0.05}
ABSOLUTE_RESOLUTION = {"contact_index": 0.02, "contact_thumb": 0.02, **{f"rms_{s}": 0.2 for s in DOF_SLOTS}}


def override(key: str, value) -> str:
    text = OmegaConf.to_yaml(OmegaConf.create({"v": value})).strip()[3:]  # YAML flow of one value
    if isinstance(value, list) or OmegaConf.is_list(value):
        text = "[" + ",".join(str(v) for v in value) + "]"
    return f"{key}={text}"


def variants(hand: str) -> dict[str, list[str]]:
    default = compose_config([f"hand={hand}"])
    out = {"full": [FULL]}
    for name, keys in CHANGES.items():
        out[f"full + {name}"] = [FULL, *(override(k, OmegaConf.select(default, k)) for k in keys)]
    out["default"] = []
    for n in FEWER_ITERATIONS:
        out[f"default, {n} iterations"] = [f"physics.pybullet.solver_iterations={n}"]
    return out


def measures(rec, settle: int = 100) -> dict[str, float]:
    err = np.degrees(rec.q - rec.q_des)[settle:]
    row = {"rotation": abs(rec.rotation),
           "contact_index": float(np.isin(rec.contact, (1, 3)).mean()),
           "contact_thumb": float(np.isin(rec.contact, (2, 3)).mean()),
           "peak_force": float((rec.force_index + rec.force_thumb).max())}
    row.update({f"rms_{s}": float(np.sqrt(np.mean(err[:, i] ** 2))) for i, s in enumerate(DOF_SLOTS)})
    return row


def run(hands, objects, n: int) -> pd.DataFrame:
    rows = []
    for hand in hands:
        named = variants(hand)
        for obj in objects:
            sims = {name: make_simulation(compose_config([f"hand={hand}", f"object={obj}", *ov])) for name, ov in named.items()}
            q_des = [sims["full"].hand.out_to_q_des(o) for o in trajectories(n, sims["full"].steps, seed=1)]
            for k, q in enumerate(q_des):
                for name, sim in sims.items():  # interleaved, so that the timings share the machine's load
                    t0 = time.perf_counter()
                    rec = sim.run_trial(q)
                    rows.append({"hand": hand, "object": obj, "variant": name, "trial": k,
                                 "ms": (time.perf_counter() - t0) * 1e3, **measures(rec)})
            for sim in sims.values():
                sim.close()
            print(f"{hand} {obj}: {n} trials × {len(sims)} variants", file=sys.stderr)
    return pd.DataFrame(rows)


def paired_interval(d: np.ndarray, rng, resamples: int = 2000) -> tuple[float, float, float]:
    """Mean of paired differences and its 95% percentile-bootstrap interval."""
    means = d[rng.integers(0, len(d), (resamples, len(d)))].mean(axis=1)
    return float(d.mean()), float(np.quantile(means, 0.025)), float(np.quantile(means, 0.975))


def compare(trials: pd.DataFrame) -> pd.DataFrame:
    """Per hand, object, variant and measure: the variant's mean, the full model's, the paired
    difference with its interval, and whether they differ: the interval excludes 0 and the
    difference is larger than the measure's resolution."""
    rng = np.random.default_rng(0)
    out = []
    for (hand, obj), cell in trials.groupby(["hand", "object"], sort=False):
        base = cell[cell.variant == "full"].sort_values("trial")
        for variant, v in cell.groupby("variant", sort=False):
            v = v.sort_values("trial")
            for m in MEASURES:
                mean, lo, hi = paired_interval(v[m].to_numpy() - base[m].to_numpy(), rng)
                full = base[m].mean()
                resolution = RELATIVE_RESOLUTION[m] * full if m in RELATIVE_RESOLUTION else ABSOLUTE_RESOLUTION[m]
                out.append({"hand": hand, "object": obj, "variant": variant, "measure": m,
                            "value": v[m].mean(), "full": full, "diff": mean, "lo": lo, "hi": hi,
                            "differs": bool((lo > 0 or hi < 0) and abs(mean) > resolution), "ms": v.ms.median()})
    return pd.DataFrame(out)


def summary(table: pd.DataFrame) -> str:
    lines = ["| hand | object | variant | ms/trial | mean abs rotation (rad) | Δ vs full [95%] | "
             "measures that differ |", "|---|---|---|---|---|---|---|"]
    for (hand, obj, variant), g in table.groupby(["hand", "object", "variant"], sort=False):
        rot = g[g.measure == "rotation"].iloc[0]
        differ = ", ".join(f"{r.measure} {r['diff']:+.3g} [{r.lo:+.3g}, {r.hi:+.3g}]" for _, r in g[g.differs].iterrows())
        lines.append(f"| {hand} | {obj} | {variant} | {rot.ms:.1f} | {rot.value:.2f} | "
                     f"{rot['diff']:+.2f} [{rot.lo:+.2f}, {rot.hi:+.2f}] | {differ or '—'} |")
    verdict = ["", "| hand | variant | objects on which some measure differs | which |", "|---|---|---|---|"]
    for (hand, variant), g in table[table.variant != "full"].groupby(["hand", "variant"], sort=False):
        bad = g[g.differs]
        verdict.append(f"| {hand} | {variant} | {bad.object.nunique()} of {g.object.nunique()} | "
                       f"{', '.join(sorted(set(bad.measure))) or '—'} |")
    return "\n".join(lines + verdict) + "\n"


def learning_comparison(full: Path, default: Path) -> pd.DataFrame:
    """The short learning runs: per hand and CPG, each model's final rewards over the seeds, and whether
    each model's mean lies inside the other's range (docs/physics.md's rule)."""
    import json
    rows = []
    for model, folder in (("full", full), ("default", default)):
        for result in sorted(folder.glob("*/result.json")):
            r = json.loads(result.read_text())
            rows.append({"model": model, "hand": r["hand"], "cpg": r["cpg"], "seed": r["seed"],
                         "final_reward": r["final_reward"], "wall_time_s": r["wall_time_s"]})
    runs = pd.DataFrame(rows)
    out = []
    for (hand, cpg), g in runs.groupby(["hand", "cpg"], sort=False):
        f, d = g[g.model == "full"].final_reward, g[g.model == "default"].final_reward
        out.append({"hand": hand, "cpg": cpg, "full": " ".join(f"{v:.1f}" for v in f),
                    "default": " ".join(f"{v:.1f}" for v in d), "full_mean": f.mean(), "default_mean": d.mean(),
                    "within": bool(f.min() <= d.mean() <= f.max() and d.min() <= f.mean() <= d.max()),
                    "seeds": f"{len(f)}/{len(d)}"})
    return pd.DataFrame(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--learning", nargs=2, type=Path, metavar=("FULL", "DEFAULT"),
                    help="compare the short learning runs' sweep folders instead of running trials")
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--hands", nargs="+", default=["icub", "dlr"])
    ap.add_argument("--objects", nargs="+", default=list(OBJECTS))
    ap.add_argument("--out", type=Path, default=Path("outputs/physics_study"))
    args = ap.parse_args()
    if args.learning:
        print(learning_comparison(*args.learning).round(2).to_string(index=False))
        return
    trials = run(args.hands, args.objects, args.trials)
    args.out.mkdir(parents=True, exist_ok=True)
    name = "_".join(args.hands)
    trials.to_csv(args.out / f"trials_{name}.csv", index=False, float_format="%.6g")
    table = compare(trials)
    table.to_csv(args.out / f"comparison_{name}.csv", index=False, float_format="%.6g")
    text = summary(table)
    (args.out / f"summary_{name}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
