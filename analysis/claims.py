"""The paper's claims 1–4 (docs/reproduction.md, "The claims, engine by engine"), checked on the final-reward table — ours and, on the same cells, the paper's.

Each claim is split into checks that count: on how many objects (or shapes, or cells) the claim's
statement holds, out of how many it can be asked of. The same checks run on the paper's Tables 3
and 4 restricted to the hands, objects and CPGs that were run here, so that every count has the
paper's own beside it (a check the paper itself fails would not be a fair reading of its claim).
All numbers are means over finished seeds (``tables.final_reward_table``); an ablation's levels
(``loading.SPLIT_KEYS``) are checked apart, never averaged together.

Claim 1 (iCub > DLR) compares each hand's best CPG per object, then every CPG cell; claim 2 (size)
takes the best CPG per object along small → medium → large of each shape: the iCub "falls" where
the large object's reward is below the small one's, and the DLR "barely changes" where its relative
spread across the three sizes, (max − min) / mean, is below the iCub's; claim 3 asks which CPG is
best per object; claim 4 comes from ``learning_speed`` (CPG-H faster than the best single CPG; seeds
ending on different gate mixtures — L1 distance ≥ ``MIXTURE_L1`` — with final rewards within
``SAME_REWARD`` of each other).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from . import paper_values
from .learning_speed import EARLY_FRACTION
from .selection import cpg_label, hand_label
from .keys import SIZES, SPLIT_KEYS, cpg_key, cpg_sort_key, rows_at, split_groups, split_label, varying_split_keys
from .markdown import table as markdown_table
from .markdown import write_csv_and_markdown

MIXTURE_L1 = 0.5     # of 2: a quarter of the way from one mixture to a disjoint one
SAME_REWARD = 0.10   # the seeds' final rewards within 10% of their largest (max − min ≤ 10% of max)
ALTERNATING_PER_S = 1.0   # finger_alternations per second of the rollout: index and thumb take turns
COLUMNS = ["claim", "check", *SPLIT_KEYS, "holds", "of", "detail", "paper_holds", "paper_of",
           "paper_detail"]

# The checks' names, and the paper's best CPG per hand and object group (claim 3): one wording for
# every table that counts the claims (here and claims_over_seeds.py).
ICUB_ABOVE_DLR_BEST = "iCub > DLR, each hand's best CPG per object"
ICUB_ABOVE_DLR_PER_CPG = "iCub > DLR, per CPG"
ICUB_FALLS_WITH_SIZE = "iCub: large below small, per shape"
DLR_FLATTER = "DLR: spread across sizes below the iCub's, per shape"
PAPER_BEST = (("icub", "H", lambda r: r["size"] in ("small", "medium"), "small and medium objects"),
              ("icub", "C", lambda r: r["size"] == "large", "large objects"),
              ("dlr", "C", lambda r: r["shape"] in ("sphere", "cylinder"), "spheres and cylinders"),
              ("dlr", "H", lambda r: r["shape"] == "cube", "cubes"))   # (hand, CPG, where, objects)


def s_worst_check(hand) -> str:
    return f"{hand_label(hand)}: CPG-S worst"


def best_on_check(hand, cpg, objects: str) -> str:
    return f"{hand_label(hand)}: {cpg_label(cpg)} best on {objects}"


def alternates_check(hand) -> str:
    return (f"{hand_label(hand)}: the best CPG alternates thumb and index "
            f"(≥ {ALTERNATING_PER_S:g} change/s, last rollout)")


def learns_check(hand) -> str:
    return f"{hand_label(hand)} learns: final reward above the first {EARLY_FRACTION:.0%}'s, per object × CPG"


def h_faster_check(hand) -> str:
    return f"{hand_label(hand)}: CPG-H reaches the common level before the best single CPG"


def h_earlier_check(hand) -> str:
    return f"{hand_label(hand)}: CPG-H's reward over the first {EARLY_FRACTION:.0%} above the best single CPG's"


def claim_split_keys(frame: pd.DataFrame) -> list[str]:
    """The SPLIT_KEYS the claims are checked apart by: those that vary within some hand."""
    return sorted({k for _h, t in frame.groupby("hand") for k in varying_split_keys(t)}, key=SPLIT_KEYS.index)


def short_number(x: float) -> str:
    """One decimal from 10 on, two below."""
    return f"{x:.1f}" if abs(x) >= 10 else f"{x:.2f}"


def _obj(size, shape) -> str:
    return f"{size} {shape}"


def _best(cells: pd.DataFrame) -> pd.DataFrame:
    """Per hand × object, in the table's order: the best CPG's row (ties: the first)."""
    return cells.loc[cells.groupby(["hand", "size", "shape"], sort=False)["value"].idxmax()]


def _check(claim, check, hits: list[bool], detail: str) -> dict:
    return {"claim": claim, "check": check, "holds": int(sum(hits)), "of": len(hits), "detail": detail}


def _ratio_check(cells: pd.DataFrame) -> list[dict]:
    """Claim 1: the iCub's reward above the DLR's, best CPG per object and per CPG cell."""
    if not {"icub", "dlr"} <= set(cells["hand"]):
        return []
    best = _best(cells).set_index(["hand", "size", "shape"])["value"]
    out = []
    i, d = best.xs("icub"), best.xs("dlr")
    both = i.index.intersection(d.index)
    if len(both):
        r = (i[both] / d[both]).replace([np.inf, -np.inf], np.nan)
        lost = [_obj(*k) for k in both if not i[k] > d[k]]
        out.append(_check(1, ICUB_ABOVE_DLR_BEST, [i[k] > d[k] for k in both],
                          f"ratio {short_number(r.min())}–{short_number(r.max())}×"
                          + (f"; not on {', '.join(lost)}" if lost else "")))
    v = cells.set_index(["hand", "size", "shape", "cpg"])["value"]
    i, d = v.xs("icub"), v.xs("dlr")
    both = i.index.intersection(d.index)
    if len(both):
        lost = [f"{cpg_label(k[2])} {_obj(*k[:2])}" for k in both if not i[k] > d[k]]
        out.append(_check(1, ICUB_ABOVE_DLR_PER_CPG, [i[k] > d[k] for k in both],
                          f"not on {', '.join(lost)}" if lost else "all"))
    return out


def _size_checks(cells: pd.DataFrame) -> list[dict]:
    """Claim 2, per shape with all three sizes, best CPG per object."""
    best = _best(cells)
    falls, spread, parts = {}, {}, {}
    for (hand, shape), s in best.groupby(["hand", "shape"], sort=False):
        s = s.set_index("size")["value"]
        if not set(SIZES) <= set(s.index):
            continue
        vals = s[list(SIZES)].to_numpy(dtype=float)
        falls[(hand, shape)] = vals[-1] < vals[0]
        spread[(hand, shape)] = (vals.max() - vals.min()) / vals.mean() if vals.mean() else np.nan
        parts.setdefault(hand, []).append(f"{shape}s " + " → ".join(short_number(x) for x in vals)
                                          + (f" ({(vals[-1] / vals[0] - 1) * 100:+.0f}%)" if vals[0] else ""))
    out = []
    icub = [sh for (h, sh) in falls if h == "icub"]
    if icub:
        out.append(_check(2, ICUB_FALLS_WITH_SIZE, [falls[("icub", sh)] for sh in icub],
                          "; ".join(parts["icub"])))
    shapes = [sh for (h, sh) in spread if h == "dlr" and ("icub", sh) in spread]
    if shapes:
        out.append(_check(2, DLR_FLATTER,
                          [spread[("dlr", sh)] < spread[("icub", sh)] for sh in shapes],
                          "; ".join(parts["dlr"]) + "; relative spread DLR / iCub "
                          + ", ".join(f"{sh} {spread[('dlr', sh)]:.2f} / {spread[('icub', sh)]:.2f}"
                                      for sh in shapes)))
    return out


def _best_cpg_checks(cells: pd.DataFrame) -> list[dict]:
    """Claim 3: S worst; the paper's best CPG per hand and object group."""
    out = []
    cpgs = set(cells["cpg"])
    if "S" in cpgs and len(cpgs) > 1:
        worst = cells.loc[cells.groupby(["hand", "size", "shape"], sort=False)["value"].idxmin()]
        for hand in ("icub", "dlr"):
            w = worst[worst["hand"] == hand]
            if len(w):
                other = [f"{_obj(r.size, r.shape)} ({cpg_label(r.cpg)})" for r in w.itertuples() if r.cpg != "S"]
                out.append(_check(3, s_worst_check(hand), (w["cpg"] == "S").tolist(),
                                  f"not on {', '.join(other)}" if other else "all"))
    best = _best(cells)
    for hand, cpg, where, label in PAPER_BEST:
        b = best[(best["hand"] == hand) & best.apply(where, axis=1)] if len(best) else best
        if cpg not in cpgs or b.empty:
            continue
        won = [f"{_obj(r.size, r.shape)} {cpg_label(r.cpg)}" for r in b.itertuples() if r.cpg != cpg]
        out.append(_check(3, best_on_check(hand, cpg, label),
                          (b["cpg"] == cpg).tolist(), f"instead: {', '.join(won)}" if won else "all"))
    return out


def finger_checks(cells: pd.DataFrame, finger_use: pd.DataFrame | None) -> list[dict]:
    """Claim 3's "the best CPG uses the thumb alternately with the index", per hand: does the best
    CPG's last rollout (mean over its seeds) alternate at ≥ ALTERNATING_PER_S; and which CPGs do."""
    cells = cells.dropna(subset=["value"])
    if finger_use is None or finger_use.empty or cells.empty:
        return []
    f = finger_use.assign(hand=finger_use["hand"].map(paper_values.paper_hand), cpg=finger_use["cpg"].map(cpg_key))
    rate = f.groupby(["hand", "size", "shape", "cpg"], sort=False)["alternations_per_s"].mean()
    out = []
    best = _best(cells)
    for hand in ("icub", "dlr"):
        b = [r for r in best[best["hand"] == hand].itertuples() if (hand, r.size, r.shape, r.cpg) in rate.index]
        if not b:
            continue
        alt = [rate[(hand, r.size, r.shape, r.cpg)] >= ALTERNATING_PER_S for r in b]
        per_cpg = rate.xs(hand, level="hand").groupby(level="cpg", sort=False)
        which = ", ".join(f"{cpg_label(c)} {int((v >= ALTERNATING_PER_S).sum())}/{len(v)}"
                          for c, v in sorted(per_cpg, key=lambda cv: cpg_sort_key(cv[0])))
        yes = [f"{_obj(r.size, r.shape)} ({cpg_label(r.cpg)})" for r, a in zip(b, alt) if a]
        out.append(_check(3, alternates_check(hand), alt,
                          (f"on {', '.join(yes)}" if yes else "on none") + f"; objects where each CPG does: {which}"))
    return out


def reward_checks(cells: pd.DataFrame) -> list[dict]:
    """Claims 1–3 on ``cells`` (columns hand ∈ {icub, dlr}, size, shape, cpg key, value; one row
    per hand × object × CPG, NaN values dropped)."""
    cells = cells.dropna(subset=["value"])
    if cells.empty:
        return []
    return _ratio_check(cells) + _size_checks(cells) + _best_cpg_checks(cells)


def speed_checks(summary: pd.DataFrame | None, mixtures: pd.DataFrame | None) -> list[dict]:
    """Claim 4 per hand from ``learning_speed``: its summary's H rows and its gate mixtures (objects
    with two seeds or more)."""
    out = []
    for hand in ("icub", "dlr"):
        name = hand_label(hand)
        if summary is not None and len(summary):
            c = summary[summary["hand"].map(paper_values.paper_hand) == hand]
            if len(c):
                up = c["final_reward"] > c["early_reward"]
                out.append(_check(1, learns_check(hand),
                                  up.tolist(), f"not on {_cells_where(c, ~up)}" if not up.all() else "all"))
        if summary is not None and len(summary) and "h_faster" in summary:
            h = summary[(summary["hand"].map(paper_values.paper_hand) == hand) & summary["h_faster"].notna()]
            if len(h):
                out.append(_check(4, h_faster_check(hand),
                                  (h["h_faster"] == 1).tolist(), _objects_where(h, h["h_faster"] == 1)))
                out.append(_check(4, h_earlier_check(hand),
                                  (h["h_earlier"] == 1).tolist(), _objects_where(h, h["h_earlier"] == 1)))
        if mixtures is not None and len(mixtures):
            m = mixtures[(mixtures["hand"].map(paper_values.paper_hand) == hand) & (mixtures["n"] >= 2)]
            if len(m):
                same = m["reward_spread"] <= SAME_REWARD
                diff = m["max_gate_distance"] >= MIXTURE_L1
                out.append(_check(4, f"{name}: CPG-H's seeds end on different gate mixtures (L1 ≥ {MIXTURE_L1})",
                                  diff.tolist(), f"largest L1 per object {m['max_gate_distance'].min():.2f}–"
                                  f"{m['max_gate_distance'].max():.2f}; seeds {m['n'].min()}–{m['n'].max()}"))
                if diff.any():
                    out.append(_check(4, f"{name}: … of them with final rewards within {SAME_REWARD:.0%}",
                                      (same[diff]).tolist(), _objects_where(m, diff & same)))
    return out


def _cells_where(rows: pd.DataFrame, hit: pd.Series) -> str:
    return ", ".join(f"{cpg_label(r.cpg)} {_obj(r.size, r.shape)}" for r in rows[hit].itertuples())


def _objects_where(rows: pd.DataFrame, hit: pd.Series) -> str:
    names = [_obj(r.size, r.shape) for r in rows[hit].itertuples()]
    return f"on {', '.join(names)}" if names else "on none"


def _cells(rows: pd.DataFrame, column: str) -> pd.DataFrame:
    return pd.DataFrame({"hand": rows["hand"].map(paper_values.paper_hand), "size": rows["size"],
                         "shape": rows["shape"], "cpg": rows["cpg"].map(cpg_key),
                         "value": rows[column].astype(float)}).dropna(subset=["hand"])


def claims_table(table: pd.DataFrame, speed_summary: pd.DataFrame | None = None,
                 mixtures: pd.DataFrame | None = None, finger_use: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per check and SPLIT_KEYS levels: ``holds`` of ``of`` here, and the paper's own count
    on the same cells (claim 4: none — the paper gives no per-object speeds or gates)."""
    rows = []
    if table.empty:
        return pd.DataFrame(columns=COLUMNS)
    for levels, t in split_groups(table, claim_split_keys(table)):
        cells = _cells(t, "mean")
        ours = reward_checks(cells) + finger_checks(cells, rows_at(finger_use, levels))
        paper = {(c["claim"], c["check"]): c for c in reward_checks(_cells(t[t["mean"].notna()], "paper"))}
        if speed_summary is not None and len(speed_summary):
            ours += speed_checks(rows_at(speed_summary, levels), rows_at(mixtures, levels))
        ours.sort(key=lambda c: c["claim"])   # stable: the checks of a claim in the order made
        for c in ours:
            p = paper.get((c["claim"], c["check"]), {})
            rows.append({**c, **levels, "paper_holds": p.get("holds", np.nan), "paper_of": p.get("of", np.nan),
                         "paper_detail": p.get("detail", "")})
    return pd.DataFrame(rows, columns=COLUMNS)


def to_markdown(claims: pd.DataFrame, left_out: str = "") -> str:
    """The checks per ablation level beside the paper's; ``left_out``: a closing line on the runs not
    counted (hinge_stability.left_out_note)."""
    lines = []
    keys = varying_split_keys(claims)
    for levels, c in (split_groups(claims) if keys else [({}, claims)]):
        if keys:
            lines += [f"### {split_label(levels, keys)}", ""]
        lines += markdown_table(["#", "check", "here", "paper's table, same cells"],
                                ([r.claim, r.check, f"{r.holds} of {r.of} — {r.detail}",
                                  f"{int(r.paper_holds)} of {int(r.paper_of)} — {r.paper_detail}"
                                  if np.isfinite(r.paper_holds) else "—"] for r in c.itertuples()))
        lines.append("")
    lines.append("Means over finished seeds of the final reward (mean over the last 5% of trials); best "
                 "CPG per hand and object. The paper's column runs the same checks on its Tables 3–4, "
                 "restricted to the hands, objects and CPGs run here. Claim 4: learning_speed.md.")
    if left_out:
        lines += ["", left_out]
    return "\n".join(lines) + "\n"


def draw_claims(table: pd.DataFrame, out_dir, speed_summary=None, mixtures=None, finger_use=None,
                left_out: str = "") -> list:
    """What draw_all writes: [(name, files, data)] — claims.{csv,md}; nothing without a check."""
    c = claims_table(table, speed_summary, mixtures, finger_use)
    if c.empty:
        return []
    return [("claims", write_csv_and_markdown(c, out_dir, "claims", to_markdown(c, left_out)), c)]
