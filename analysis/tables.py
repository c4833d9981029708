"""Final-reward tables (paper Tables 3 and 4): per hand × object × CPG, mean ± std over seeds.

A run's final reward is the mean reward over its last 5% of trials (SPEC §2; computed by the
loader, ``runs.runs.final_reward``). Only finished runs (result.json present) enter the means;
unfinished ones are counted in ``n_unfinished`` and never averaged in.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import paper_values
from .figures.common import cpg_label, cpgs_of, hand_label, objects_of, plt
from .loading import Runs, cpg_key

COLUMNS = ["hand", "object", "size", "shape", "cpg", "mean", "std", "n", "n_unfinished", "seeds",
           "best", "paper", "paper_best"]


def final_reward_table(runs: Runs) -> pd.DataFrame:
    """Tidy table, one row per hand × object × CPG (CPGs of that hand that have any run)."""
    r = runs.runs
    rows = []
    paper = paper_values.final_rewards()
    paper = paper.assign(cpg=paper["cpg"].map(cpg_key))
    pidx = paper.set_index(["hand", "size", "shape", "cpg"])["final_reward"]
    for hand in runs.hands:
        h = r[r["hand"] == hand]
        ph = paper_values.paper_hand(hand)
        for obj, size, shape in objects_of(h):
            o = h[h["object"] == obj]
            for cpg in cpgs_of(o):
                g = o[o["cpg"] == cpg]
                fin = g[g["finished"]]
                vals = fin["final_reward"].to_numpy(dtype=float)
                key = (ph, size, shape, cpg_key(cpg))
                rows.append({
                    "hand": hand, "object": obj, "size": size, "shape": shape, "cpg": cpg,
                    "mean": float(np.mean(vals)) if len(vals) else np.nan,
                    "std": float(np.std(vals, ddof=1)) if len(vals) > 1 else np.nan,
                    "n": len(vals), "n_unfinished": int((~g["finished"]).sum()),
                    "seeds": " ".join(str(s) for s in sorted(fin["seed"].dropna().tolist())),
                    "paper": float(pidx[key]) if key in pidx.index else np.nan,
                })
    t = pd.DataFrame(rows, columns=COLUMNS[:-2] + ["paper"])
    if t.empty:
        return pd.DataFrame(columns=COLUMNS)
    grp = t.groupby(["hand", "object"], sort=False)
    t["best"] = t["mean"].notna() & (t["mean"] == grp["mean"].transform("max"))
    t["paper_best"] = t["paper"].notna() & (t["paper"] == grp["paper"].transform("max"))
    return t[COLUMNS]


def _fmt(m, s) -> str:
    if not np.isfinite(m):
        return "—"
    return f"{m:.2f} ± {s:.2f}" if np.isfinite(s) else f"{m:.2f}"


def to_markdown(table: pd.DataFrame) -> str:
    """Per hand: rows objects, columns CPGs; 'ours (paper)'; our best per object in bold,
    the paper's best per object marked with *."""
    lines = []
    for hand, h in table.groupby("hand", sort=False):
        cpgs = cpgs_of(h)
        n_tab = {"icub": "Table 3", "dlr": "Table 4"}.get(paper_values.paper_hand(hand) or "", "")
        lines.append(f"### {hand_label(hand)}" + (f" (paper's {n_tab})" if n_tab else ""))
        lines.append("")
        lines.append("| object | " + " | ".join(cpg_label(c) for c in cpgs) + " |")
        lines.append("|---|" + "---|" * len(cpgs))
        for obj, o in h.groupby("object", sort=False):
            row = o.iloc[0]
            cells = []
            for c in cpgs:
                e = o[o["cpg"] == c]
                if e.empty:
                    cells.append("")
                    continue
                e = e.iloc[0]
                v = _fmt(e["mean"], e["std"])
                if e["best"]:
                    v = f"**{v}**"
                v += f" (n={e['n']}" + (f", {e['n_unfinished']} unfinished" if e["n_unfinished"] else "") + ")"
                if np.isfinite(e["paper"]):
                    v += f" · paper {e['paper']:.2f}" + ("*" if e["paper_best"] else "")
                cells.append(v)
            lines.append(f"| {row['size']} {row['shape']} | " + " | ".join(cells) + " |")
        lines.append("")
    lines.append("Mean ± std over finished seeds of the mean reward over the last 5% of trials (rad); "
                 "**bold**: best CPG per object here; *: the paper's best per object.")
    return "\n".join(lines) + "\n"


def plot_final_reward_heatmap(table: pd.DataFrame, hand):
    """Heat map rows objects × columns CPGs, cell = mean ± std (paper value below); best boxed."""
    from matplotlib.patches import Rectangle

    h = table[table["hand"] == hand]
    objs = list(dict.fromkeys(h["object"]))
    cpgs = cpgs_of(h)
    m = np.full((len(objs), len(cpgs)), np.nan)
    for _, e in h.iterrows():
        m[objs.index(e["object"]), cpgs.index(e["cpg"])] = e["mean"]
    fig, ax = plt.subplots(figsize=(1.9 * len(cpgs) + 2.2, 0.55 * len(objs) + 1.6))
    im = ax.imshow(np.ma.masked_invalid(m), cmap="viridis", aspect="auto")
    fig.colorbar(im, ax=ax, label="final reward (rad)")
    labels = {o: f"{s} {sh}" for o, s, sh in h[["object", "size", "shape"]].itertuples(index=False)}
    ax.set_yticks(range(len(objs)), [labels[o] for o in objs])
    ax.set_xticks(range(len(cpgs)), [cpg_label(c) for c in cpgs])
    ax.set_xlabel("CPG")
    ax.set_ylabel("object")
    finite = m[np.isfinite(m)]
    mid = (finite.min() + finite.max()) / 2 if finite.size else 0
    for _, e in h.iterrows():
        i, j = objs.index(e["object"]), cpgs.index(e["cpg"])
        txt = _fmt(e["mean"], e["std"])
        if e["n"] < h["n"].max() or e["n_unfinished"]:
            txt += f" (n={e['n']})"
        if np.isfinite(e["paper"]):
            txt += f"\n(paper {e['paper']:.2f}{'*' if e['paper_best'] else ''})"
        colour = "black" if np.isfinite(e["mean"]) and e["mean"] > mid else "white"
        ax.text(j, i, txt, ha="center", va="center", fontsize=7, color=colour,
                fontweight="bold" if e["best"] else "normal")
        if e["best"]:
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="red", lw=2.5,
                                   label="best"))
    ax.set_title(f"Final reward — {hand_label(hand)} (mean ± std over seeds; red box: best; "
                 f"*: paper's best)", fontsize=9)
    fig.tight_layout()
    return fig


def write_tables(table: pd.DataFrame, out_dir) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv, md = out_dir / "final_reward.csv", out_dir / "final_reward.md"
    table.to_csv(csv, index=False, float_format="%.4f")
    md.write_text(to_markdown(table))
    return [csv, md]
