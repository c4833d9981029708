"""The size law on the finger probe (no learner): the calibration's best index rhythms again, each rollout
taken apart into the terms of analysis/size_law.py, and the size exponents per hand.

    python scripts/size_law_probe.py [--calibration results/calibration] [--top 15] [--set physics=mujoco]

From the committed probe trials (docs/calibration.md) at the calibrated friction, per hand × object, the
`--top` index rhythms that turned the object farthest are run again on the real simulation with full
sensing (thumb parked, as the probe ran them), and their rollouts give strokes, rotation per stroke, tip
travel, transmission, grip and coast (analysis.size_law.law_terms). Prints the exponents (b of value ∝
r^b, a level per shape) and the medians per size; `--out FILE.csv` keeps the rows. Same trials, same
numbers. Bad input: one line, exit 2.
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis import size_law  # noqa: E402
from cpg_lab.config.compose import compose_config  # noqa: E402
from cpg_lab.model.objects import object_radius  # noqa: E402
from cpg_lab.sim.engines import make_simulation  # noqa: E402

_spec = importlib.util.spec_from_file_location("finger_probe", ROOT / "scripts" / "finger_probe.py")
finger_probe = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(finger_probe)

FRICTION = 0.01  # N·m: the calibrated hinge on both engines (docs/calibration.md)
RHYTHM = ["nu", *[f"{a}.{s}" for s in finger_probe.INDEX for a in ("R", "C", "phi")]]
VALUES = ("rotation", "strokes", "rotation_per_stroke", "travel_per_stroke", "transmission", "grip", "coast_share")


def best_rhythms(calibration: Path, top: int) -> pd.DataFrame:
    files = sorted(calibration.glob("trials_*.csv"))
    if not files:
        raise SystemExit(f"error: {calibration}: no trials_*.csv (the probe's trials, docs/calibration.md)")
    t = pd.concat([pd.read_csv(f) for f in files], ignore_index=True)
    t = t[np.isclose(t["friction"], FRICTION) & (t["condition"] == "index")]
    return t.sort_values("rotation", ascending=False, kind="stable").groupby(["hand", "object"], sort=False).head(top)


def law_rows(rhythms: pd.DataFrame, overrides) -> pd.DataFrame:
    rows = []
    for (hand, obj), cell in rhythms.groupby(["hand", "object"], sort=False):
        cfg = compose_config([f"hand={hand}", f"object={obj}", f"object.hinge_friction={FRICTION}", *overrides])
        sim = make_simulation(cfg)
        try:
            t = np.arange(sim.steps) * float(cfg.controller.control_dt)
            radius = float(object_radius(cfg.object))
            mu = float(cfg.object.friction) * float(cfg.hand.friction)
            for _, r in cell.iterrows():
                rec = sim.run_trial(sim.hand.out_to_q_des(finger_probe.outs({k: r[k] for k in RHYTHM}, t)))
                ro = pd.DataFrame(rec.columns())
                rows.append({"engine": cfg.physics.engine, "hand": hand, "object": obj, "shape": cfg.object.shape,
                             "size": obj.split("_")[1], "cpg": "index", "sample": int(r["sample"]),
                             "radius_m": radius, "probe_rotation": float(r["rotation"]),
                             **size_law.law_terms(ro, radius, mu, FRICTION)})
        finally:
            sim.close()
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--calibration", default=str(ROOT / "results" / "calibration"))
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="config overrides (as run.py's)")
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    if a.top < 2:
        print("error: --top must be at least 2 (an exponent needs rhythms to spread)", file=sys.stderr)
        return 2
    law = law_rows(best_rhythms(Path(a.calibration), a.top), a.set)
    # the probe's record is the same trial run again: a different rotation is a different simulation
    drift = float(np.max(np.abs(law["rotation"] - law["probe_rotation"])))
    rows = []
    for hand, d in law.groupby("hand", sort=False):
        for v in VALUES:
            med = d.groupby("size")[v].median()
            rows.append({"engine": d["engine"].iloc[0], "hand": hand, "value": v,
                         **size_law.size_exponent(d, v, levels=("shape",)),
                         **{f"median_{s}": med.get(s, np.nan) for s in ("small", "medium", "large")}})
    print(size_law.to_markdown(pd.DataFrame(rows)))
    print(f"size_law_probe: {len(law)} rhythms; largest |rotation − the probe's| {drift:.2e} rad")
    if a.out:
        law.to_csv(a.out, index=False, float_format="%.6g")
    return 0


if __name__ == "__main__":
    sys.exit(main())
