"""Can the thumb add to the index? A probe of the model (no learner): random rhythms on the real simulation.

    python scripts/finger_probe.py [--hands icub dlr] [--objects sphere_small sphere_large cube_small]
                                   [--samples 100] [--top 5] [--added 20] [--seed 0] [--out outputs/finger_probe.csv]
                                   [--set object.hinge_damping=0.01 ...]     # config overrides, as run.py's
                                   [--set physics=mujoco]                    # the other engine

Why: in the grid the strong CPGs (C, H) flick the object with one finger and keep the other away, where
the paper's best CPGs alternate thumb and index (docs/reproduction.md, Figs 6-14). Whether that is the
learner's choice or the model's is asked here without a learner. Per hand × object, every trial a
rhythm out_k = clip(R_k (C_k + cos(2π ν t + φ_k)), 0, 1) (the form of Eq. 3) on the DOFs that move, out
0 (extended, abducted away) on the parked ones:

1. ``index``: FE_I and AA_I move, the thumb is parked — ``samples`` random rhythms;
2. ``thumb``: FE_T and ROT_T move, the index is parked — ``samples`` random rhythms;
3. ``index+thumb``: each of the ``top`` best index rhythms again, with ``added`` random thumb rhythms at
   the same ν (any phase): does any thumb motion add to the best index flicks?

Writes one row per trial (condition, rhythm parameters, reward, contact shares, finger alternations, engine) to
``--out`` and prints per cell: the best and 90th-percentile reward of each condition, and for
``index+thumb`` the best ratio to its index rhythm alone. Same seed, same numbers.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cpg_lab.config.compose import compose_config  # noqa: E402  (the real composition of conf/)

from analysis.measures import finger_alternations  # noqa: E402
from cpg_lab.sim.engines import make_simulation  # noqa: E402  (PyBullet or MuJoCo, as physics=NAME chooses)
from cpg_lab.model.hand import DOF_SLOTS  # noqa: E402
from cpg_lab.records import coast_share  # noqa: E402  (written once: the size law reads it too)

INDEX, THUMB = ("FE_I", "AA_I"), ("FE_T", "ROT_T")
NU = (0.5, 6.0)            # Hz: the learner's range of ν
AMPLITUDE = (0.05, 0.5)    # R: out spans up to R (C + 1) ≤ 1
CENTRE = (0.0, 1.5)        # C


def oscillation(t: np.ndarray, nu: float, amplitude: float, centre: float, phase: float) -> np.ndarray:
    """One DOF's out, clip(R (C + cos(2π ν t + φ)), 0, 1) — Eq. 3's form with a settled oscillator."""
    return np.clip(amplitude * (centre + np.cos(2 * math.pi * nu * t + phase)), 0.0, 1.0)


def draw(rng: np.random.Generator, slots, nu=None) -> dict:
    """Random rhythm parameters for ``slots`` (ν drawn unless given)."""
    p = {"nu": float(rng.uniform(*NU)) if nu is None else nu}
    for s in slots:
        p[f"R.{s}"], p[f"C.{s}"], p[f"phi.{s}"] = (float(rng.uniform(*AMPLITUDE)), float(rng.uniform(*CENTRE)),
                                                    float(rng.uniform(-math.pi, math.pi)))
    return p


def outs(params: dict, t: np.ndarray) -> np.ndarray:
    """(steps, 4) out in DOF_SLOTS order: the rhythm where ``params`` has one, 0 (parked) elsewhere."""
    o = np.zeros((len(t), len(DOF_SLOTS)))
    for i, s in enumerate(DOF_SLOTS):
        if f"R.{s}" in params:
            o[:, i] = oscillation(t, params["nu"], params[f"R.{s}"], params[f"C.{s}"], params[f"phi.{s}"])
    return o


def trial(sim, params: dict, t: np.ndarray) -> dict:
    rec = sim.run_trial(sim.hand.out_to_q_des(outs(params, t)))
    return {"reward": sim.reward(rec), "rotation": abs(rec.rotation), "coast": coast_share(rec.object_angle, rec.contact),
            **rec.contact_fractions(), "alternations": finger_alternations(rec.contact)}


def probe(hand: str, obj: str, samples: int, top: int, added: int, seed: int, overrides=(),
          conditions=("index", "thumb")) -> pd.DataFrame:
    cfg = compose_config([f"hand={hand}", f"object={obj}", *overrides])
    sim = make_simulation(cfg)
    t = np.arange(sim.steps) * float(cfg.controller.control_dt)
    rng = np.random.default_rng([seed, sum(map(ord, hand + obj))])
    rows = []
    try:
        for condition, slots in (("index", INDEX), ("thumb", THUMB)):
            if condition not in conditions:
                continue
            for k in range(samples):
                p = draw(rng, slots)
                rows.append({"condition": condition, "sample": k, "base": -1, **p, **trial(sim, p, t)})
        index = pd.DataFrame([r for r in rows if r["condition"] == "index"])
        for _, best in index.nlargest(top, "reward").iterrows():
            base = {k: best[k] for k in ("nu", *[f"{a}.{s}" for s in INDEX for a in ("R", "C", "phi")])}
            for k in range(added):
                p = {**base, **draw(rng, THUMB, nu=base["nu"])}
                rows.append({"condition": "index+thumb", "sample": k, "base": int(best["sample"]),
                             "base_reward": float(best["reward"]), **p, **trial(sim, p, t)})
    finally:
        sim.close()
    return pd.DataFrame(rows).assign(hand=hand, object=obj, overrides=" ".join(overrides), engine=cfg.physics.engine)


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per hand × object × condition: best and 90th-percentile reward, and the best trial's contact
    shares and alternations; for index+thumb also the best ratio to its index rhythm alone."""
    out = []
    for (hand, obj, cond), g in df.groupby(["hand", "object", "condition"], sort=False):
        b = g.loc[g["reward"].idxmax()]
        row = {"hand": hand, "object": obj, "condition": cond, "n": len(g), "best": b["reward"],
               "p90": float(g["reward"].quantile(0.9)), "best_index": b["contact.index"],
               "best_thumb": b["contact.thumb"], "best_both": b["contact.both"],
               "best_alternations": int(b["alternations"])}
        if cond == "index+thumb":
            row["best_gain"] = float((g["reward"] / g["base_reward"]).max())
        out.append(row)
    return pd.DataFrame(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hands", nargs="+", default=["icub", "dlr"])
    ap.add_argument("--objects", nargs="+", default=["sphere_small", "sphere_large", "cube_small"])
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--top", type=int, default=5)
    ap.add_argument("--added", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "outputs" / "finger_probe.csv"))
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="config overrides (as run.py's)")
    a = ap.parse_args(argv)
    df = pd.concat([probe(h, o, a.samples, a.top, a.added, a.seed, a.set) for h in a.hands for o in a.objects],
                   ignore_index=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(out, index=False, float_format="%.6g")
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(summary(df).round(3).to_string(index=False))
    print(f"finger_probe: {len(df)} trials in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
