"""analysis/claims.py (the paper's claims 1–4, docs/reproduction.md): the checks on tables whose answers are known — the
paper's own Tables 3–4, made-up cells built to pass or fail each check — and through draw_all on
synthetic run folders, an ablation's levels apart."""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(Path(__file__).resolve().parent)]

import synthetic_runs as syn  # noqa: E402

import analysis  # noqa: E402
from analysis import claims, paper_values  # noqa: E402

SIZES, SHAPES, CPGS = ("small", "medium", "large"), ("sphere", "cylinder", "cube"), ("S", "M", "C", "H")


def paper_cells() -> pd.DataFrame:
    return paper_values.final_rewards().rename(columns={"final_reward": "value"})


def by_check(checks: list[dict]) -> dict:
    return {c["check"]: c for c in checks}


def test_the_papers_own_table_passes_its_claims_as_stated():
    """Claims 1–3 on Tables 3–4, against counts read off the CSV by a plain loop."""
    p = paper_cells()
    v = {(r.hand, r.size, r.shape, r.cpg): r.value for r in p.itertuples()}
    objs = [(sz, sh) for sz in SIZES for sh in SHAPES]
    best = {(h, o): max(CPGS, key=lambda c: v[(h, *o, c)]) for h in ("icub", "dlr") for o in objs}
    worst = {(h, o): min(CPGS, key=lambda c: v[(h, *o, c)]) for h in ("icub", "dlr") for o in objs}
    ratios = [v[("icub", *o, best[("icub", o)])] / v[("dlr", *o, best[("dlr", o)])] for o in objs]

    c = by_check(claims.reward_checks(p))
    one = c["iCub > DLR, each hand's best CPG per object"]
    assert (one["holds"], one["of"]) == (9, 9)
    assert one["detail"] == f"ratio {min(ratios):.2f}–{max(ratios):.2f}×"
    assert (c["iCub > DLR, per CPG"]["holds"], c["iCub > DLR, per CPG"]["of"]) == (36, 36)
    assert c["iCub: large below small, per shape"]["holds"] == 3
    assert c["DLR: spread across sizes below the iCub's, per shape"]["holds"] == 3
    for hand, label in (("icub", "iCub"), ("dlr", "DLR/HIT II")):
        s = c[f"{label}: CPG-S worst"]
        assert (s["holds"], s["of"]) == (sum(worst[(hand, o)] == "S" for o in objs), 9)
    # "usually worst": the paper's own S is not the worst on one object per hand
    assert c["iCub: CPG-S worst"]["detail"] == "not on small sphere (CPG-M)"
    assert c["DLR/HIT II: CPG-S worst"]["detail"] == "not on large cube (CPG-C)"
    small_medium = [o for o in objs if o[0] != "large"]
    h = c["iCub: CPG-H best on small and medium objects"]
    assert (h["holds"], h["of"]) == (sum(best[("icub", o)] == "H" for o in small_medium), 6) == (5, 6)
    assert h["detail"] == "instead: medium cube CPG-M"
    for check in ("iCub: CPG-C best on large objects", "DLR/HIT II: CPG-C best on spheres and cylinders",
                  "DLR/HIT II: CPG-H best on cubes"):
        assert c[check]["holds"] == c[check]["of"] and c[check]["detail"] == "all"


def made_up_cells(icub, dlr) -> pd.DataFrame:
    """Every hand × object × CPG with value ``f(size, shape, cpg)`` per hand."""
    rows = [{"hand": h, "size": sz, "shape": sh, "cpg": c, "value": f(sz, sh, c)}
            for h, f in (("icub", icub), ("dlr", dlr)) for sz in SIZES for sh in SHAPES for c in CPGS]
    return pd.DataFrame(rows)


def test_checks_fail_where_the_cells_are_built_to_fail():
    drop = {"small": 10.0, "medium": 8.0, "large": 6.0}
    gain = {"S": 0.1, "M": 0.5, "C": 1.0, "H": 0.9}

    def icub(sz, sh, c):   # falls with size except for cubes (rising); C best everywhere
        return (drop[sz] if sh != "cube" else 16.0 - drop[sz]) * gain[c]

    def dlr(sz, sh, c):    # flat in size; H best on cubes; S best on the large cube
        g = dict(gain, H=1.2) if sh == "cube" else gain
        return 5.0 * (g[c] if (sz, sh) != ("large", "cube") else {"S": 2.0}.get(c, g[c]))

    c = by_check(claims.reward_checks(made_up_cells(icub, dlr)))
    one = c["iCub > DLR, each hand's best CPG per object"]   # cubes: small 6 = 6, large 10 = 10 (not >)
    assert (one["holds"], one["of"]) == (7, 9) and one["detail"].endswith("; not on small cube, large cube")
    two = c["iCub: large below small, per shape"]
    assert (two["holds"], two["of"]) == (2, 3) and "cubes 6.00 → 8.00 → 10.0 (+67%)" in two["detail"]
    # the DLR is flat but on the large cube (S 10 best): spreads 0 / 0 on spheres and cylinders,
    # cubes 6 → 6 → 10 over iCub's 6 → 8 → 10
    flat = c["DLR: spread across sizes below the iCub's, per shape"]
    assert (flat["holds"], flat["of"]) == (2, 3)
    assert "cube 0.55 / 0.50" in flat["detail"]
    s = c["DLR/HIT II: CPG-S worst"]
    assert (s["holds"], s["of"]) == (8, 9) and s["detail"] == "not on large cube (CPG-M)"
    assert (c["iCub: CPG-H best on small and medium objects"]["holds"]) == 0
    assert c["iCub: CPG-C best on large objects"]["holds"] == 3
    cubes = c["DLR/HIT II: CPG-H best on cubes"]
    assert (cubes["holds"], cubes["of"]) == (2, 3) and cubes["detail"] == "instead: large cube CPG-S"


def test_a_check_is_only_asked_where_its_cells_were_run():
    p = paper_cells()
    one_hand = by_check(claims.reward_checks(p[p["hand"] == "icub"]))
    assert not [k for k in one_hand if "DLR" in k]          # no comparison with a hand not run
    no_h = by_check(claims.reward_checks(p[p["cpg"] != "H"]))
    assert not [k for k in no_h if "CPG-H best" in k]       # nor a best CPG not run
    some = by_check(claims.reward_checks(p[p["size"] != "large"]))
    assert "iCub: large below small, per shape" not in some and "iCub: CPG-C best on large objects" not in some
    assert claims.reward_checks(p.assign(value=np.nan)) == []


@pytest.fixture(scope="module")
def ablation_runs(tmp_path_factory):
    """Both hands × 2 objects × S, C, H × 2 seeds, at two hinge dampings (0, and 1e-4 N·m·s/rad, which
    every object carries at both hands' steps): damped, every reward ÷ 4 and CPG-H's × 3 (so that H wins
    there); CPG-H's seeds end on gate mixtures far apart."""
    root = tmp_path_factory.mktemp("claims")
    job = 0
    for damping in (0.0, 1e-4):
        for hand in ("icub", "dlr"):
            for shape in ("sphere", "cube"):
                for cpg in ("S", "C", "H"):
                    for seed in (0, 1):
                        base = {"S": 1.0, "C": 10.0, "H": 8.0}[cpg] * (2.0 if hand == "icub" else 1.0)
                        if damping:
                            base = base / 4 * (3.0 if cpg == "H" else 1.0)
                        r = base * (1 - np.exp(-np.arange(200) / 20.0)) * (1 + 0.02 * seed)
                        d = syn.write_run(root / str(job), hand, shape, "small", cpg, seed, 200, rollout_trials=[],
                                          rewards=r, object_cfg={"hinge_damping": damping})
                        if cpg == "H":
                            t = pd.read_parquet(d / "trials.parquet")
                            for j, g in zip("SMC", [(0.0, 0.1, 0.9), (0.0, 0.9, 0.1)][seed]):
                                t[f"gate.{j}"] = np.float32(g)
                            t.to_parquet(d / "trials.parquet")
                        job += 1
    return analysis.load_runs(root, quiet=True)


@pytest.mark.slow
def test_draw_all_writes_the_claims_per_ablation_level(ablation_runs, tmp_path):
    done = analysis.draw_all(ablation_runs, tmp_path, window=1, details=False, quiet=True)
    c = done["claims"]["data"]
    assert set(c["hinge_damping"]) == {0.0, 1e-4}
    free = c[c["hinge_damping"] == 0.0].set_index("check")
    damped = c[c["hinge_damping"] == 1e-4].set_index("check")
    one = "iCub > DLR, each hand's best CPG per object"
    assert (free.loc[one, "holds"], free.loc[one, "of"]) == (2, 2) and free.loc[one, "detail"] == "ratio 2.00–2.00×"
    for hand in ("iCub", "DLR/HIT II"):
        learns = f"{hand} learns: final reward above the first 20%'s, per object × CPG"
        assert (free.loc[learns, "holds"], free.loc[learns, "of"]) == (6, 6)
        mix = f"{hand}: CPG-H's seeds end on different gate mixtures (L1 ≥ 0.5)"
        assert (damped.loc[mix, "holds"], damped.loc[mix, "of"]) == (2, 2)
        same = f"{hand}: … of them with final rewards within 10%"
        assert damped.loc[same, "holds"] == 2                                   # 2% apart
    # which CPG is best flips with the level, and the paper's column is on the same cells (S, C, H)
    cubes = "DLR/HIT II: CPG-H best on cubes"
    assert (free.loc[cubes, "holds"], damped.loc[cubes, "holds"]) == (0, 1)
    assert free.loc[cubes, "paper_holds"] == damped.loc[cubes, "paper_holds"] == 1
    assert np.isnan(free.loc["iCub: CPG-H reaches the common level before the best single CPG", "paper_holds"])
    md = (tmp_path / "claims.md").read_text()
    assert md.count("### ") == 2
    csv = pd.read_csv(tmp_path / "claims.csv")
    assert len(csv) == len(c) and {"holds", "of", "paper_holds", "hinge_damping"} <= set(csv.columns)


# --- claim 3's "the best CPG uses the thumb alternately with the index" -----------------------

@pytest.mark.parametrize("contact, n", [
    ([0, 1, 1, 0, 2, 2, 0, 1], 2),        # index, thumb, index
    ([1, 2, 1, 2, 1], 4),
    ([1, 3, 1, 3], 2),                    # the thumb joins twice; letting go is no alternation
    ([3, 0, 3, 2, 0, 2], 0),              # both, then the index lets go: the thumb never took over
    ([2, 2, 0, 0, 2], 0), ([], 0), ([0, 0], 0)])
def test_finger_alternations_counts_the_touch_passing_between_fingers(contact, n):
    from analysis.measures import finger_alternations
    assert finger_alternations(np.array(contact)) == n


def test_finger_use_of_an_antiphase_rollout(tmp_path):
    """The synthetic rollout's index and thumb touch in antiphase (one episode each per cycle): its
    alternations are its touching episodes less one, counted here from the contact column's edges."""
    from analysis.measures import finger_use_data
    syn.write_run(tmp_path / "0", "dlr", "sphere", "small", "M", 0, 40, rollout_trials=[39])
    runs = analysis.load_runs(tmp_path, quiet=True)
    f = finger_use_data(runs)
    assert len(f) == 1
    c = runs.rollout(f["run"].iloc[0])["contact"].to_numpy()
    touching = c[c > 0]
    episodes = 1 + int(np.sum(touching[1:] != touching[:-1]))
    assert not (c == 3).any() and episodes > 20
    row = f.iloc[0]
    assert row["alternations"] == episodes - 1
    assert row["alternations_per_s"] == pytest.approx((episodes - 1) / (len(c) * 0.01))
    assert row[["none", "index", "thumb", "both"]].sum() == pytest.approx(1.0)
    assert row["index"] == pytest.approx(np.mean(c == 1)) and row["both"] == 0


def test_the_best_cpgs_alternation_is_checked_per_hand():
    p = paper_cells()
    # the paper's best: iCub H (small, medium) and C (large) ... made-up rates: only M and H alternate,
    # and H on the small objects alone
    rows = [{"hand": h, "size": sz, "shape": sh, "cpg": c, "seed": s,
             "alternations_per_s": (5.0 if c == "M" or (c == "H" and sz == "small") else 0.2) + 0.1 * s}
            for h in ("icub", "dlr") for sz in SIZES for sh in SHAPES for c in CPGS for s in (0, 1)]
    c = by_check(claims.finger_checks(p, pd.DataFrame(rows)))
    icub = c["iCub: the best CPG alternates thumb and index (≥ 1 change/s, last rollout)"]
    # the paper's iCub best: H on 5 small/medium objects (3 small), M on the medium cube, C on 3 large
    assert (icub["holds"], icub["of"]) == (4, 9)
    assert icub["detail"].startswith("on small sphere (CPG-H), small cylinder (CPG-H), small cube (CPG-H), "
                                     "medium cube (CPG-M);")
    assert icub["detail"].endswith("CPG-S 0/9, CPG-M 9/9, CPG-C 0/9, CPG-H 3/9")
    dlr = c["DLR/HIT II: the best CPG alternates thumb and index (≥ 1 change/s, last rollout)"]
    assert (dlr["holds"], dlr["of"]) == (1, 9)                     # the small cube's H
    assert claims.finger_checks(p, None) == []
