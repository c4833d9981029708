"""The claims over seeds as Markdown (claims_over_seeds.md; the rule: docs/analysis.md, "Claims over
seeds"): the checks per ablation level, side by side where a split key varies, then each check's units."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .claims import short_number
from .claims_over_seeds import CONFIDENCE, REPLICATES, SeedClaims
from .keys import rows_at, split_groups, split_label, varying_split_keys
from .markdown import table as markdown_table


def _interval(e, lo, hi) -> str:
    if not np.isfinite(e):
        return "—"
    n = short_number
    return n(e) + (f" [{n(lo)}, {n(hi)}]" if np.isfinite(lo) else "")


def _count(r) -> str:
    return "—" if pd.isna(r.count) else f"{r.count} [{r.count_lo}, {r.count_hi}] of {r.units - r.too_few}"


def side_by_side(checks: pd.DataFrame, keys: list[str]) -> list[str]:
    """Markdown lines: one row per check, one column per level of ``keys`` (e.g. PyBullet | MuJoCo),
    each cell the check's verdict and its count [interval] of units; a check a level lacks is '—'."""
    groups = split_groups(checks, keys)
    labels = [split_label(lv, keys) for lv, _ in groups]
    order = list(dict.fromkeys(zip(checks["claim"], checks["check"])))
    rows = []
    for claim, check in order:
        cells = []
        for _lv, g in groups:
            r = next(g[(g["claim"] == claim) & (g["check"] == check)].itertuples(), None)
            cells.append("—" if r is None else f"**{r.verdict}** {_count(r)}")
        rows.append([claim, check, *cells])
    return markdown_table(["#", "check", *labels], rows) + [""]


def to_markdown(c: SeedClaims, left_out: str = "") -> str:
    """The claims table per ablation level (first side by side where there are levels), then each
    check's units; ``left_out``: a closing line on the runs not counted (hinge_stability.left_out_note)."""
    lines = []
    keys = varying_split_keys(c.checks)
    if keys:
        lines += [f"### The checks at each level of {', '.join(keys)}", "", *side_by_side(c.checks, keys)]
    for levels, checks in (split_groups(c.checks, keys) if keys else [({}, c.checks)]):
        if keys:
            lines += [f"### {split_label(levels, keys)}", ""]
        lines += markdown_table(
            ["#", "check", "verdict", f"units with estimate > 0 [{CONFIDENCE:.0%}]", "bar",
             "units held / not held / undecided / too few seeds"],
            ([r.claim, r.check, f"**{r.verdict}**", _count(r), "—" if pd.isna(r.bar) else f"{r.bar} ({r.bar_from})",
              f"{r.held} / {r.not_held} / {r.undecided} / {r.too_few}"] for r in checks.itertuples()))
        lines.append("")
        units = rows_at(c.units, levels)
        for r in checks.itertuples():
            u = units[(units["check"] == r.check) & (units["claim"] == r.claim)]
            lines += [f"#### {r.claim}. {r.check}", "", f"Estimate: {r.comparison} (> 0: as the paper claims).", ""]
            lines += markdown_table(
                ["unit", "estimate [interval]", "seeds agreeing", "verdict", "paper", "detail"],
                ([x.unit, _interval(x.estimate, x.ci_lo, x.ci_hi),
                  "—" if pd.isna(x.seeds_agree) else f"{x.seeds_agree} of {x.n_seeds}", x.verdict,
                  "—" if not np.isfinite(x.paper) else short_number(x.paper), x.detail] for x in u.itertuples()))
            lines.append("")
    lines.append(f"Intervals: {CONFIDENCE:.0%} percentile bootstrap over seeds ({REPLICATES} replicates, paired by "
                 "seed). "
                 "Verdict of a unit: held where its interval lies above 0, not held below, undecided where it "
                 "reaches 0; of a check: its count's interval against the bar (the paper's own count on the same "
                 "units, or every unit where the paper's tables cannot answer). docs/analysis.md, "
                 "\"Claims over seeds\".")
    if left_out:
        lines += ["", left_out]
    return "\n".join(lines) + "\n"
