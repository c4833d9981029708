"""The paper's claims 1–4 counted over seeds: every comparison a claim makes, on every object, shape or
cell it is asked of, with a bootstrap interval over the seeds and the seeds that agree; a verdict per
comparison and per check by the rule of docs/analysis.md ("Claims over seeds"), fixed before the
5-seed grid was read.

A *unit* is one comparison of one check (claims.py's checks, in its words) on one object, shape or
cell. Its ``estimate`` is signed so that > 0 is what the paper claims (e.g. the iCub's best CPG's
final reward minus the DLR's, on one object), and is a function of cell means over seeds: the best
CPG is chosen again in every bootstrap replicate. A unit reads the seeds that every cell it compares
finished (its ``seeds``); with fewer than ``MIN_SEEDS`` it is reported as too few, never dropped. The
cells asked of are every hand × object × CPG of the loaded runs (per ablation level), so a cell not
run yet, or whose runs are all unfinished or invalid, shows as a unit with too few seeds.

- interval: the 95% percentile interval of the estimate over ``REPLICATES`` bootstrap replicates; a
  replicate draws as many seeds as the unit has, with replacement, the same draw for all its cells
  (paired by seed: seed s of every cell is one replicate of the grid) and for every unit with the same
  seeds (so that a check's count is resampled jointly); the draws are fixed (``BOOTSTRAP_SEED``);
- seeds agreeing: the estimate on each seed alone, counted where it is > 0;
- verdict: ``HELD`` where the interval lies above 0, ``NOT_HELD`` where it lies below, ``UNDECIDED``
  where it reaches 0 (``TOO_FEW`` with fewer than MIN_SEEDS seeds);
- per check: ``count`` = the units with estimate > 0 (too few left out), its 95% interval over the same
  replicates, and the ``bar`` it is held to: the paper's own count on the same units (the same
  estimate on its Tables 3–4) where those tables answer the check, else every unit; held where the
  count's interval lies at or above the bar, not held where it lies below, undecided otherwise.

The gate mixtures (claim 4: seeds that end on different mixtures with the same final reward) are a
property of the set of seeds, not of a mean over them: their unit counts the pairs of seeds that do
(held with one pair or more), without an interval.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from itertools import combinations
from typing import Callable

import numpy as np
import pandas as pd

from cpg_lab.records import gate_column

from . import claims, learning_speed, paper_values
from .keys import CPG_ORDER, SIZES, SPLIT_KEYS, cpg_key, rows_at, split_groups
from .loading import Runs
from .selection import cpg_label, hand_label, objects_of
from .statistics import paired_draws, percentile_interval

REPLICATES = 2000
BOOTSTRAP_SEED = 0
CONFIDENCE = 0.95
MIN_SEEDS = 2
HELD, NOT_HELD, UNDECIDED, TOO_FEW = "held", "not held", "undecided", "too few seeds"
HANDS = ("icub", "dlr")   # the paper's hands, in its order
EARLY = f"first {learning_speed.EARLY_FRACTION:.0%}"   # a quantity's name: the mean reward over the early trials
UNIT_COLUMNS = ["claim", "check", *SPLIT_KEYS, "unit", "comparison", "estimate", "ci_lo", "ci_hi", "n_seeds",
                "seeds", "seeds_agree", "verdict", "paper", "detail"]
CHECK_COLUMNS = ["claim", "check", *SPLIT_KEYS, "comparison", "units", "too_few", "held", "not_held", "undecided",
                 "count", "count_lo", "count_hi", "bar", "bar_from", "verdict"]
COUNT_COLUMNS = ("count", "count_lo", "count_hi", "bar")   # whole numbers, blank with too few seeds


@dataclass(frozen=True)
class Unit:
    """One comparison: per-seed values of the cell quantities it reads, and the estimate made of their
    means (rows × values → rows; > 0: as the paper claims)."""
    claim: int
    check: str
    unit: str
    comparison: str
    values: tuple          # pd.Series per quantity (index: seed; name: the cell and quantity)
    estimate: Callable[[np.ndarray], np.ndarray]
    paper: tuple | None = None   # the same quantities on the paper's tables; None where they lack them
    specifics: str = ""          # what this unit's comparison fixes that others' differ in (its detail's head)


# ---------------------------------------------------------------------- estimates (rows × values → rows)
def first_minus_rest(k: int):
    """The best of the first ``k`` values minus the best of the others."""
    return lambda m: m[:, :k].max(axis=1) - m[:, k:].max(axis=1)


def lowest_rest_minus_first(m: np.ndarray) -> np.ndarray:
    """The lowest of the other values minus the first (> 0: the first is the lowest)."""
    return m[:, 1:].min(axis=1) - m[:, 0]


def spread_of_bests(block: np.ndarray, k: int) -> np.ndarray:
    """(max − min) / mean over sizes of the best of each size's ``k`` values (rows × sizes·k)."""
    best = block.reshape(len(block), -1, k).max(axis=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (best.max(axis=1) - best.min(axis=1)) / best.mean(axis=1)


def spread_difference(k: int):
    """The first hand's spread_of_bests minus the second's (each hand: sizes × ``k`` CPGs)."""
    return lambda m: spread_of_bests(m[:, :m.shape[1] // 2], k) - spread_of_bests(m[:, m.shape[1] // 2:], k)


def _picked(m: np.ndarray, k: int) -> np.ndarray:
    """Of ``m``'s 2k columns, the first k's value where the last k's is highest (the best CPG's other
    quantity: the first k hold it per CPG, the last k the final rewards)."""
    return m[:, :k][np.arange(len(m)), m[:, k:].argmax(axis=1)]


def best_cpgs_minus(k: int, level: float):
    """The best CPG's quantity (``_picked`` of the 2k columns) minus ``level``."""
    return lambda m: _picked(m, k) - level


def first_minus_best_cpgs(k: int):
    """The first column minus the best CPG's quantity (``_picked`` of the 2k columns after it)."""
    return lambda m: m[:, 0] - _picked(m[:, 1:], k)


# ---------------------------------------------------------------------- the bootstrap
def seed_draws(seeds: tuple) -> np.ndarray:
    """(REPLICATES, n) positions into ``seeds`` drawn with replacement: the same for every unit with
    these seeds, fixed by BOOTSTRAP_SEED."""
    return paired_draws(seeds, REPLICATES, BOOTSTRAP_SEED)


def common_seeds(values) -> tuple:
    """The seeds every one of ``values`` has a value at, ascending."""
    sets = [set(v.dropna().index) for v in values]
    return tuple(sorted(set.intersection(*sets))) if sets else ()


def unit_verdict(lo: float, hi: float) -> str:
    return HELD if lo > 0 else NOT_HELD if hi < 0 else UNDECIDED


def evaluate(unit: Unit) -> tuple[dict, np.ndarray | None]:
    """(its row of the comparisons table, its REPLICATES bootstrap estimates; None with too few seeds)."""
    seeds = common_seeds(unit.values)
    paper = float(unit.estimate(np.array([unit.paper]))[0]) if unit.paper is not None else np.nan
    row = {"claim": unit.claim, "check": unit.check, "unit": unit.unit, "comparison": unit.comparison,
           "n_seeds": len(seeds), "seeds": " ".join(str(s) for s in seeds), "paper": paper}
    head = f"{unit.specifics}; " if unit.specifics else ""
    if len(seeds) < MIN_SEEDS:
        counts = [(v.name, v.dropna().index.nunique()) for v in unit.values]
        short = [f"{name} {n}" for name, n in counts if n < MIN_SEEDS]
        return {**row, "estimate": np.nan, "ci_lo": np.nan, "ci_hi": np.nan, "seeds_agree": np.nan,
                "verdict": TOO_FEW, "detail": head + "seeds: " + (", ".join(short) if short else "none in common")}, None
    means = [x.dropna().groupby(level=0).mean() for x in unit.values]   # a seed run twice: its mean
    v = np.array([[m[s] for s in seeds] for m in means])                 # values × seeds
    estimate = float(unit.estimate(v.mean(axis=1)[None, :])[0])
    per_seed = unit.estimate(v.T)
    boot = unit.estimate(v[:, seed_draws(seeds)].mean(axis=2).T)
    lo, hi = percentile_interval(boot, CONFIDENCE)
    return {**row, "estimate": estimate, "ci_lo": lo, "ci_hi": hi, "seeds_agree": int((per_seed > 0).sum()),
            "verdict": unit_verdict(lo, hi),
            "detail": head + "per seed " + ", ".join(f"{s}: {claims.short_number(e)}" for s, e in zip(seeds, per_seed))}, boot


# ---------------------------------------------------------------------- the cells' values per seed
class SeedValues:
    """Per cell (paper hand, size, shape, CPG key) and quantity, the values of its runs per seed (a
    seed run twice: the mean of its runs: ``per_run``), and the grid of cells asked of: every hand ×
    object × CPG of ``grid`` (runs on the same keys, finished or not)."""

    def __init__(self, per_run: pd.DataFrame, grid: pd.DataFrame):
        self.frame = per_run
        self.hands = [h for h in HANDS if (grid["hand"] == h).any()]
        self.objects = list(dict.fromkeys((size, shape) for _o, size, shape in objects_of(grid)))
        self.cpgs = [c for c in CPG_ORDER if (grid["cpg"] == c).any()]
        self._cells = dict(iter(per_run.groupby(["hand", "size", "shape", "cpg"], sort=False))) if len(per_run) else {}

    def series(self, hand, size, shape, cpg, column: str, name: str | None = None) -> pd.Series:
        g = self._cells.get((hand, size, shape, cpg))
        label = f"{hand_label(hand)} {cpg_label(cpg)} {size} {shape}" + (f" {name}" if name else "")
        if g is None or column not in g:
            return pd.Series(dtype=float, name=label)
        return g.set_index("seed")[column].astype(float).rename(label)

    def finals(self, hand, size, shape, cpgs) -> list[pd.Series]:
        return [self.series(hand, size, shape, c, "final_reward") for c in cpgs]


@functools.lru_cache(maxsize=None)
def _paper_table() -> dict:
    p = paper_values.final_rewards()
    return {(r.hand, r.size, r.shape, cpg_key(r.cpg)): float(r.final_reward) for r in p.itertuples()}


def paper_finals(cells) -> tuple | None:
    """The paper's final rewards of ``cells`` ((hand, size, shape, cpg) each); None if one is not there."""
    p = _paper_table()
    return tuple(p[c] for c in cells) if all(c in p for c in cells) else None


def _obj(size, shape) -> str:
    return f"{size} {shape}"


# ---------------------------------------------------------------------- the units of claims 1–4
def reward_units(sv: SeedValues) -> list[Unit]:
    """Claims 1–3 on the final rewards, in claims.py's checks and order."""
    out, cpgs, objs = [], sv.cpgs, sv.objects
    if set(HANDS) <= set(sv.hands):
        k = len(cpgs)
        for size, shape in objs:
            cells = [(h, size, shape, c) for h in HANDS for c in cpgs]
            out.append(Unit(1, claims.ICUB_ABOVE_DLR_BEST, _obj(size, shape),
                            "iCub − DLR final reward, each hand's best CPG",
                            tuple(sv.series(*c, "final_reward") for c in cells), first_minus_rest(k),
                            paper_finals(cells)))
        for size, shape in objs:
            for c in cpgs:
                cells = [(h, size, shape, c) for h in HANDS]
                out.append(Unit(1, claims.ICUB_ABOVE_DLR_PER_CPG, f"{cpg_label(c)} {_obj(size, shape)}",
                                "iCub − DLR final reward", tuple(sv.series(*x, "final_reward") for x in cells),
                                first_minus_rest(1), paper_finals(cells)))
    shapes = [sh for sh in dict.fromkeys(sh for _s, sh in objs) if all((s, sh) in objs for s in SIZES)]
    if "icub" in sv.hands:
        for shape in shapes:
            cells = [("icub", size, shape, c) for size in (SIZES[0], SIZES[-1]) for c in cpgs]
            out.append(Unit(2, claims.ICUB_FALLS_WITH_SIZE, f"{shape}s", "small − large final reward, best CPG",
                            tuple(sv.series(*x, "final_reward") for x in cells), first_minus_rest(len(cpgs)),
                            paper_finals(cells)))
    if set(HANDS) <= set(sv.hands):
        for shape in shapes:
            cells = [(h, size, shape, c) for h in HANDS for size in SIZES for c in cpgs]
            out.append(Unit(2, claims.DLR_FLATTER, f"{shape}s",
                            "iCub − DLR relative spread across sizes ((max − min) / mean), best CPG",
                            tuple(sv.series(*x, "final_reward") for x in cells), spread_difference(len(cpgs)),
                            paper_finals(cells)))
    if "S" in cpgs and len(cpgs) > 1:
        order = ["S"] + [c for c in cpgs if c != "S"]
        for hand in sv.hands:
            for size, shape in objs:
                cells = [(hand, size, shape, c) for c in order]
                out.append(Unit(3, claims.s_worst_check(hand), _obj(size, shape),
                                "lowest other CPG − CPG-S final reward",
                                tuple(sv.series(*x, "final_reward") for x in cells), lowest_rest_minus_first,
                                paper_finals(cells)))
    for hand, cpg, where, label in claims.PAPER_BEST:
        if hand not in sv.hands or cpg not in cpgs or len(cpgs) < 2:
            continue
        order = [cpg] + [c for c in cpgs if c != cpg]
        for size, shape in objs:
            if where({"size": size, "shape": shape}):
                cells = [(hand, size, shape, c) for c in order]
                out.append(Unit(3, claims.best_on_check(hand, cpg, label), _obj(size, shape),
                                f"{cpg_label(cpg)} − best other CPG final reward",
                                tuple(sv.series(*x, "final_reward") for x in cells), first_minus_rest(1),
                                paper_finals(cells)))
    return out


def alternation_units(sv: SeedValues) -> list[Unit]:
    """Claim 3's "the best CPG alternates thumb and index": the best CPG's (by final reward, chosen again
    in each replicate) alternations per second of its last rollout, minus ALTERNATING_PER_S."""
    if "alternations_per_s" not in sv.frame or sv.frame["alternations_per_s"].isna().all():
        return []
    return [Unit(3, claims.alternates_check(hand), _obj(size, shape),
                 f"the best CPG's alternations per s − {claims.ALTERNATING_PER_S:g}",
                 (*[sv.series(hand, size, shape, c, "alternations_per_s", "alternations/s") for c in sv.cpgs],
                  *sv.finals(hand, size, shape, sv.cpgs)), best_cpgs_minus(len(sv.cpgs), claims.ALTERNATING_PER_S))
            for hand in sv.hands for size, shape in sv.objects]


def learning_units(sv: SeedValues) -> list[Unit]:
    """Claim 1's "both hands learn": final reward minus the first 20%'s mean, per hand × object × CPG."""
    return [Unit(1, claims.learns_check(hand), f"{cpg_label(c)} {_obj(size, shape)}",
                 f"final − first {learning_speed.EARLY_FRACTION:.0%}'s mean reward",
                 (sv.series(hand, size, shape, c, "final_reward"),
                  sv.series(hand, size, shape, c, "early_reward", EARLY)), first_minus_rest(1))
            for hand in sv.hands for size, shape in sv.objects for c in sv.cpgs]


def earlier_units(sv: SeedValues) -> list[Unit]:
    """Claim 4's "CPG-H learns faster", by the reward over the first 20%: CPG-H's minus the best single
    CPG's (by final reward, chosen again in each replicate)."""
    single = [c for c in sv.cpgs if c in learning_speed.SINGLE]
    if "H" not in sv.cpgs or not single:
        return []
    k = len(single)
    return [Unit(4, claims.h_earlier_check(hand), _obj(size, shape),
                 f"CPG-H − best single CPG's mean reward over the first {learning_speed.EARLY_FRACTION:.0%}",
                 (sv.series(hand, size, shape, "H", "early_reward", EARLY),
                  *[sv.series(hand, size, shape, c, "early_reward", EARLY) for c in single],
                  *sv.finals(hand, size, shape, single)), first_minus_best_cpgs(k))
            for hand in sv.hands for size, shape in sv.objects]


H_FASTER_COMPARISON = "best single CPG − CPG-H trials to the common level"


def faster_units(sv: SeedValues, summary: pd.DataFrame | None, runs: Runs, window: int) -> list[Unit]:
    """Claim 4's "CPG-H learns faster", by the trials to the common level: the best single CPG's minus
    CPG-H's, per seed (a run that never reaches it counts as its length). The level and the best single
    CPG are learning_speed's (from the means over all seeds), fixed across replicates; an object without
    them (no finished CPG-H or single CPG run) is a unit without seeds."""
    if "H" not in sv.cpgs or not [c for c in sv.cpgs if c in learning_speed.SINGLE]:
        return []
    h = (summary[summary["h_faster"].notna()] if summary is not None and "h_faster" in summary
         else pd.DataFrame(columns=["hand", "size", "shape"]))
    speeds = {(paper_values.paper_hand(r.hand), r.size, r.shape): r for r in h.itertuples()}
    trials = runs.trials.groupby("run", observed=True, sort=False)
    out = []
    for hand in sv.hands:
        for size, shape in sv.objects:
            r = speeds.get((hand, size, shape))
            if r is None:
                out.append(Unit(4, claims.h_faster_check(hand), _obj(size, shape), H_FASTER_COMPARISON,
                                (pd.Series(dtype=float, name=f"{hand_label(hand)} CPG-H {size} {shape}"),),
                                first_minus_rest(1)))
                continue
            values = []
            for c in (cpg_key(r.best_single), "H"):
                f = sv.frame
                of = f[(f["hand"] == hand) & (f["size"] == size) & (f["shape"] == shape) & (f["cpg"] == c)]
                values.append(pd.Series([learning_speed.trials_to_reach(trials.get_group(x.run), r.common_level,
                                                                        window, x.n_trials) for x in of.itertuples()],
                                        index=of["seed"].to_numpy(), dtype=float,
                                        name=f"{hand_label(hand)} {cpg_label(c)} {size} {shape} trials to the level"))
            out.append(Unit(4, claims.h_faster_check(hand), _obj(size, shape), H_FASTER_COMPARISON,
                            tuple(values), first_minus_rest(1),
                            specifics=f"best single {cpg_label(r.best_single)}, common level {r.common_level:.3g}"))
    return out


def mixtures_check(hand) -> str:
    return (f"{hand_label(hand)}: two CPG-H seeds on gate mixtures ≥ {claims.MIXTURE_L1} apart (L1) with final "
            f"rewards within {claims.SAME_REWARD:.0%}")


def mixture_rows(sv: SeedValues) -> list[tuple[dict, np.ndarray | None]]:
    """Claim 4's gate mixtures, per hand × object with CPG-H runs: the pairs of seeds whose final gates
    are ≥ MIXTURE_L1 apart and whose final rewards are within SAME_REWARD of the larger."""
    gates = [gate_column(j) for j in learning_speed.GATES]
    if "H" not in sv.cpgs:
        return []
    frame = sv.frame if all(c in sv.frame for c in gates) else sv.frame.iloc[:0].assign(**{c: np.nan for c in gates})
    out = []
    for hand in sv.hands:
        for size, shape in sv.objects:
            h = frame[(frame["hand"] == hand) & (frame["size"] == size) & (frame["shape"] == shape)
                      & (frame["cpg"] == "H")].dropna(subset=gates).sort_values("seed")
            row = {"claim": 4, "check": mixtures_check(hand), "unit": _obj(size, shape),
                   "comparison": "pairs of seeds that do", "n_seeds": len(h),
                   "seeds": " ".join(str(s) for s in h["seed"]), "paper": np.nan, "ci_lo": np.nan, "ci_hi": np.nan,
                   "seeds_agree": np.nan}
            if len(h) < MIN_SEEDS:
                out.append(({**row, "estimate": np.nan, "verdict": TOO_FEW, "detail": f"seeds: {len(h)}"}, None))
                continue
            g, fin, seeds = h[gates].to_numpy(dtype=float), h["final_reward"].to_numpy(dtype=float), h["seed"].tolist()
            pairs = [(seeds[a], seeds[b]) for a, b in combinations(range(len(h)), 2)
                     if np.abs(g[a] - g[b]).sum() >= claims.MIXTURE_L1
                     and max(fin[a], fin[b]) > 0 and abs(fin[a] - fin[b]) <= claims.SAME_REWARD * max(fin[a], fin[b])]
            n_pairs = len(h) * (len(h) - 1) // 2
            which = ": " + ", ".join(f"{a}–{b}" for a, b in pairs) if pairs else ""
            out.append(({**row, "estimate": float(len(pairs)), "verdict": HELD if pairs else NOT_HELD,
                         "detail": f"{len(pairs)} of {n_pairs} pairs{which}"}, np.full(REPLICATES, float(len(pairs)))))
    return out


# ---------------------------------------------------------------------- the tables
def check_verdict(count_lo: float, count_hi: float, bar: float) -> str:
    return HELD if count_lo >= bar else NOT_HELD if count_hi < bar else UNDECIDED


def check_rows(units: pd.DataFrame, boots: list) -> pd.DataFrame:
    """Per check (and levels) of ``units`` (the comparisons table, ``boots`` beside its rows): the units'
    verdicts counted, the count of estimates > 0 with its interval, the bar and the verdict."""
    keys = ["claim", "check", *[k for k in SPLIT_KEYS if k in units]]
    rows = []
    tail = (1 - CONFIDENCE) / 2
    for lv, g in units.groupby(keys, sort=False, dropna=False):
        ok = g[g["verdict"] != TOO_FEW]
        n = g["verdict"].value_counts()
        row = {**dict(zip(keys, lv)), "comparison": g["comparison"].iloc[0], "units": len(g),
               "too_few": int(n.get(TOO_FEW, 0)), "held": int(n.get(HELD, 0)), "not_held": int(n.get(NOT_HELD, 0)),
               "undecided": int(n.get(UNDECIDED, 0))}
        if ok.empty:
            rows.append({**row, "count": np.nan, "count_lo": np.nan, "count_hi": np.nan, "bar": np.nan, "bar_from": "",
                         "verdict": TOO_FEW})
            continue
        counts = np.sum([boots[i] > 0 for i in ok.index], axis=0)
        lo = float(np.quantile(counts, tail, method="lower"))
        hi = float(np.quantile(counts, 1 - tail, method="higher"))
        from_paper = ok["paper"].notna().all()
        bar = float((ok["paper"] > 0).sum()) if from_paper else float(len(ok))
        rows.append({**row, "count": float((ok["estimate"] > 0).sum()), "count_lo": lo, "count_hi": hi, "bar": bar,
                     "bar_from": "paper" if from_paper else "all units", "verdict": check_verdict(lo, hi, bar)})
    return pd.DataFrame(rows, columns=CHECK_COLUMNS).astype({c: "Int64" for c in COUNT_COLUMNS})


@dataclass(frozen=True)
class SeedClaims:
    """The comparisons (a row per unit) and the claims table (a row per check)."""
    units: pd.DataFrame
    checks: pd.DataFrame


def on_paper_keys(frame: pd.DataFrame) -> pd.DataFrame:
    """``frame``'s rows of the paper's hands, ``hand`` and ``cpg`` as the paper's keys (icub / dlr, S M C H)."""
    return frame.assign(hand=frame["hand"].map(paper_values.paper_hand),
                        cpg=frame["cpg"].map(cpg_key)).dropna(subset=["hand"])


PER_RUN_COLUMNS = ["run", "hand", "size", "shape", "cpg", "seed", *SPLIT_KEYS, "final_reward", "early_reward",
                   "n_trials"]


def per_run_values(speed: learning_speed.SpeedTables | None, fingers: pd.DataFrame | None) -> pd.DataFrame:
    """learning_speed's per-run table (empty without it) on the paper's keys, with each run's alternations
    per second (finger_use) beside it."""
    if speed is None or speed.per_run.empty:
        return pd.DataFrame(columns=PER_RUN_COLUMNS)
    r = on_paper_keys(speed.per_run)
    if fingers is not None and len(fingers):
        r = r.merge(fingers[["run", "alternations_per_s"]], on="run", how="left")
    return r


def claims_over_seeds(runs: Runs, speed: learning_speed.SpeedTables | None, fingers: pd.DataFrame | None,
                      window: int = 50, grid: pd.DataFrame | None = None) -> SeedClaims:
    """Every unit of claims 1–4 per ablation level (claims.claim_split_keys), evaluated, and the checks:
    values from ``speed`` and ``fingers`` (of ``runs``), cells from ``grid`` (a runs table; default
    ``runs.runs``: the report passes every run on one object it loaded, unfinished and invalid ones too,
    so that their cells show as too few seeds)."""
    grid = on_paper_keys(runs.runs if grid is None else grid)
    if grid.empty:
        return SeedClaims(pd.DataFrame(columns=UNIT_COLUMNS), pd.DataFrame(columns=CHECK_COLUMNS))
    per_run = per_run_values(speed, fingers)
    rows, boots = [], []
    for levels, g in split_groups(grid, claims.claim_split_keys(grid)):
        sv = SeedValues(rows_at(per_run, levels), g)
        summary = None if speed is None else rows_at(speed.summary, levels)
        units = (reward_units(sv) + learning_units(sv) + alternation_units(sv)
                 + faster_units(sv, summary, runs, window) + earlier_units(sv))
        done = [evaluate(u) for u in units] + mixture_rows(sv)
        order = sorted(range(len(done)), key=lambda i: done[i][0]["claim"])   # stable: a claim's checks as made
        for i in order:
            rows.append({**done[i][0], **levels})
            boots.append(done[i][1])
    units = pd.DataFrame(rows, columns=UNIT_COLUMNS).astype({"seeds_agree": "Int64"})
    return SeedClaims(units, check_rows(units, boots))
