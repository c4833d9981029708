"""draw_all: every table and figure of the analysis, into one folder, as a list of steps (STEPS).

Each step declares what it reads (``needs``: fields of ``Inputs`` an earlier step computed) and what
it computes for later ones (``makes``); the computations are in the analysis modules (tables,
learning_speed, measures, claims, …), the drawing in figures/.
"""

from __future__ import annotations

import shlex
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import pandas as pd

from . import (across_objects, bounds, claims, claims_over_seeds, claims_over_seeds_markdown, factorial,
               factorial_markdown, hinge_stability,
               learning_speed, measures, tables)
from .figures import across_objects as fao
from .figures import factorial as ffx
from .figures import gates as fg
from .figures import learners as fl
from .figures import rewards as fr
from .figures import rollouts as fro
from .figures.common import save
from .figures.final_reward import plot_final_reward_heatmap
from .keys import cpg_key, split_groups, split_label
from .loading import Runs
from .markdown import table as markdown_table
from .markdown import write_csv_and_markdown
from .selection import detail_figures, details_level, hand_label, slug
from .paper_values import PAPER_FIGURES, paper_hand


def detail_figure(runs: Runs, hand, kind, obj, window: int = 50, pick="median"):
    """(data, figure) of one per-object figure, kind in figures.common.DETAIL_KINDS; figure None
    where the runs have nothing to draw."""
    if kind == "gates":
        d = fg.gate_data(runs, hand, obj, window)
        return d, (fg.plot_gates(d, hand, window) if len(d) else None)
    data_fn, plot_fn = fro.ROLLOUT_FIGURES[kind]
    d = data_fn(runs, hand, obj, pick)
    return d, (plot_fn(d, hand) if len(d) else None)


def rollout_levels(runs: Runs) -> list[tuple[str, Runs]]:
    """The runs a rollout figure is drawn from, per level of the split keys that vary within a hand
    (claims.claim_split_keys: two engines, two hinges, …) — [(name suffix, those runs)] — so that a
    figure's representative seed is never chosen across levels; [("", runs)] where nothing varies."""
    keys = claims.claim_split_keys(runs.runs)
    if not keys:
        return [("", runs)]
    return [(slug(split_label(levels, keys).replace(", ", "_")), runs.select(runs.runs["run"].isin(g["run"])))
            for levels, g in split_groups(runs.runs, keys)]


def paper_figure_index(runs: Runs, done: dict, levels: list[tuple[str, Runs]] | None = None) -> pd.DataFrame:
    """The paper's result figures (Figs 5–18) beside the files of ours that redraw them (``done``:
    draw_all's {name: {"files": ...}}; ``levels``: rollout_levels(runs), computed when not given): one row
    per paper figure, ``ours`` empty where none was drawn."""
    rows = []
    levels = rollout_levels(runs) if levels is None else levels
    suffixes = list(dict.fromkeys(["", *(sfx for sfx, _r in levels)]))   # per level, or not
    for f in PAPER_FIGURES:
        ours = [p.name for hand in runs.hands if paper_hand(hand) == f.hand for sfx in suffixes
                for p in done.get(slug(f.kind, hand, f.object, sfx), {}).get("files", [])]
        rows.append({"figure": f.number, "shows": f.shows, "ours": ", ".join(ours)})
    return pd.DataFrame(rows)


def _gif_run(runs: Runs, hand):
    """The hand's run to watch: among its runs with a rollout, finished ones first, CPG-H first, then
    the highest final reward."""
    r = runs.runs[(runs.runs["n_rollouts"] > 0) & (runs.runs["hand"] == hand)]
    if r.empty:
        return None
    r = r.assign(_f=r["finished"].astype(int), _h=(r["cpg"].map(cpg_key) == "H").astype(int))
    return r.sort_values(["_f", "_h", "final_reward"], ascending=False).iloc[0]["run"]


@dataclass
class Inputs:
    """What the steps read: the runs and the options, then what earlier steps computed."""
    everything: Runs            # every run read
    runs: Runs                  # the runs on one object (across_objects.split_runs)
    curriculum: Runs            # the runs trained across objects
    out_dir: Path
    window: int
    band: str
    formats: tuple
    pick: Any
    which: str                  # details_level
    quiet: bool
    table: pd.DataFrame | None = None                    # final_reward
    speed: learning_speed.SpeedTables | None = None      # learning_speed
    fingers: pd.DataFrame | None = None                  # finger_use
    stability: pd.DataFrame | None = None                # hinge_stability: the damped runs, valid or not
    claim_inputs: ClaimInputs | None = None              # claim_inputs: what the claims read
    levels: list = field(default_factory=list)           # rollout_levels(runs): what rollout figures are drawn per
    done: dict = field(default_factory=dict)             # {name: {"files", "data"}} written so far


Output = list  # [(name, files, data)]


@dataclass(frozen=True)
class Step:
    name: str
    run: Callable[[Inputs], Output]
    needs: tuple[str, ...] = ()   # fields of Inputs set by earlier steps
    makes: tuple[str, ...] = ()   # the fields this step sets


def _final_reward(i: Inputs) -> Output:
    i.table = tables.final_reward_table(i.runs)
    return [("final_reward_table", tables.write_tables(i.table, i.out_dir), i.table)]


def _factorial(i: Inputs) -> Output:   # size × opposition: nothing unless a hand's runs take two levels of each factor
    hands = factorial.factorial_hands(i.runs)
    if not hands:
        return []
    table = factorial.factorial_table(i.runs.runs[i.runs.runs["hand"].isin(hands)])
    out = [("factorial_table", factorial_markdown.write_factorial(table, i.out_dir), table)]
    for hand in hands:
        name = slug("factorial", hand)
        out.append((name, save(ffx.plot_interaction(table, hand), i.out_dir, name, i.formats),
                    table[table["hand"] == hand]))
    return out


def _learning_speed(i: Inputs) -> Output:   # claim 4
    i.speed = learning_speed.speed_tables(i.runs, i.window)
    return [] if i.speed is None else learning_speed.write_learning_speed(i.speed, i.out_dir, i.window)


def _csv(out_dir: Path, name: str, data: pd.DataFrame, float_format: str = "%.4f", table_name=None) -> Output:
    """<name>.csv, unless ``data`` is empty; its entry in draw_all's result under ``table_name`` (default ``name``)."""
    if not len(data):
        return []
    csv = out_dir / f"{name}.csv"
    data.to_csv(csv, index=False, float_format=float_format)
    return [(table_name or name, [csv], data)]


def _finger_use(i: Inputs) -> Output:
    i.fingers = measures.finger_use_data(i.runs)
    return _csv(i.out_dir, "finger_use", i.fingers)


def _joint_rhythm(i: Inputs) -> Output:
    return _csv(i.out_dir, "joint_rhythm", measures.joint_rhythm_data(i.runs))


def _hinge_stability(i: Inputs) -> Output:   # damped runs the physics could not carry: out of the claims
    i.stability = hinge_stability.hinge_stability_table(i.runs)
    return _csv(i.out_dir, "hinge_stability", i.stability, "%.4g")   # inertias of 1e-6 kg·m²


@dataclass(frozen=True)
class ClaimInputs:
    """What the claims read, of the valid runs only (those of hinge_stability left out)."""
    runs: Runs
    table: pd.DataFrame
    speed: learning_speed.SpeedTables | None
    fingers: pd.DataFrame | None


def _claim_inputs(i: Inputs) -> Output:
    """The final-reward table, learning speed and finger use of the valid runs: Inputs' own when every
    run is valid, else computed again without the invalid ones."""
    valid = hinge_stability.valid_runs(i.runs, i.stability)
    if valid is i.runs:
        i.claim_inputs = ClaimInputs(i.runs, i.table, i.speed, i.fingers)
    else:
        fingers = None if i.fingers is None else i.fingers[i.fingers["run"].isin(valid.runs["run"])]
        i.claim_inputs = ClaimInputs(valid, tables.final_reward_table(valid),
                                     learning_speed.speed_tables(valid, i.window), fingers)
    return []


def _claims(i: Inputs) -> Output:   # the paper's claims 1–4 (docs/reproduction.md)
    c = i.claim_inputs
    summary = None if c.speed is None else c.speed.summary
    mixtures = None if c.speed is None or not len(c.speed.mixtures) else c.speed.mixtures
    return claims.draw_claims(c.table, i.out_dir, summary, mixtures, c.fingers,
                              hinge_stability.left_out_note(i.stability))


def _claims_over_seeds(i: Inputs) -> Output:   # the same claims, every comparison with its interval over seeds
    """claims_over_seeds.{csv,md} (the checks) and claim_comparisons.csv (the units); nothing without a unit."""
    c = i.claim_inputs
    seed_claims = claims_over_seeds.claims_over_seeds(c.runs, c.speed, c.fingers, i.window, i.runs.runs)
    if seed_claims.units.empty:
        return []
    md = claims_over_seeds_markdown.to_markdown(seed_claims, hinge_stability.left_out_note(i.stability))
    return [("claims_over_seeds", write_csv_and_markdown(seed_claims.checks, i.out_dir, "claims_over_seeds", md),
             seed_claims.checks), *_csv(i.out_dir, "claim_comparisons", seed_claims.units)]


def _table5(i: Inputs) -> Output:   # Table 5 number for number
    t5 = bounds.table5_comparison(i.runs)
    if not (t5["source"] == "run").any():
        return []
    return [("table5", write_csv_and_markdown(t5, i.out_dir, "table5", bounds.table5_markdown(t5)), t5)]


def _pinned_parameters(i: Inputs) -> Output:   # the learned CPG parameters at a bound of their ranges
    return _csv(i.out_dir, "pinned_parameters", bounds.pinned_share_table(bounds.pinned_parameters(i.runs)))


def _per_hand(i: Inputs) -> Output:
    out = []
    runs, table = i.runs, i.table
    for hand in runs.hands:
        if (table["hand"] == hand).any():
            fig = plot_final_reward_heatmap(table, hand)
            out.append((f"final_reward_{hand}", save(fig, i.out_dir, slug("final_reward", hand), i.formats),
                        table[table["hand"] == hand]))
        d = fr.reward_curve_data(runs, hand, i.window, i.band)
        fig = fr.plot_reward_curves(d, hand, i.window, i.band, runs.runs[runs.runs["hand"] == hand])
        out.append((f"reward_curves_{hand}", save(fig, i.out_dir, slug("reward_curves", hand), i.formats), d))
        for sfx, level in i.levels:
            for kind, obj, _numbers in detail_figures(level.runs, hand, i.which):
                d, fig = detail_figure(level, hand, kind, obj, i.window, i.pick)
                if fig is not None:
                    name = slug(kind, hand, obj, sfx)
                    out.append((name, save(fig, i.out_dir, name, i.formats), d))
    return out


def _learners(i: Inputs) -> Output:   # several learners
    return list(fl.draw_learners(i.runs, i.out_dir, i.window, i.band, i.formats))


def _across_objects(i: Inputs) -> Output:
    """across_objects.csv (a row per curriculum run), across_objects_summary.csv, and per hand
    ``across_objects_<hand>`` (held-out bars) and ``across_objects_curves_<hand>`` (evaluations over trials)."""
    if not len(i.curriculum.runs):
        return []
    table = across_objects.held_out_table(i.everything)
    summary = across_objects.held_out_summary(table)
    out = [*_csv(i.out_dir, "across_objects", table, table_name="across_objects_table"),
           *_csv(i.out_dir, "across_objects_summary", summary)]
    for hand in [h for h in i.everything.hands if (table["hand"] == h).any()]:
        name = slug("across_objects", hand)
        out.append((name, save(fao.plot_held_out(summary, hand, table), i.out_dir, name, i.formats),
                    summary[summary["hand"] == hand]))
        d = across_objects.eval_curve_data(i.everything, hand, i.band)
        if len(d):
            name = slug("across_objects_curves", hand)
            out.append((name, save(fao.plot_eval_curves(d, hand, i.band), i.out_dir, name, i.formats), d))
    return out


def _out_vector(i: Inputs) -> Output:
    out = []
    for sfx, level in i.levels:
        d = fro.out_vector_data(level, pick=i.pick)
        if not (d["source"] == "run").any():
            continue
        name = slug("out_vector", sfx)
        csv = i.out_dir / f"{name}.csv"
        fro.out_vector_wide(d).to_csv(csv, index=False, float_format="%.4f")
        out.append((name, [csv, *save(fro.plot_out_vector(d), i.out_dir, name, i.formats)], d))
    return out


def _to_watch(i: Inputs) -> Output:   # the product draws animations (docs/replay.md); the analysis names one per hand
    for hand in i.runs.hands if not i.quiet else []:
        run = _gif_run(i.runs, hand)
        if run is not None:
            path = i.runs.run_info(run)["path"]
            print(f"analysis: to watch the {hand_label(hand)}'s rollout: python -m cpg_lab.replay {shlex.quote(path)}")
    return []


def _paper_figures(i: Inputs) -> Output:
    index = paper_figure_index(i.runs, i.done, i.levels)
    if not (index["ours"] != "").any():
        return []
    md = i.out_dir / "paper_figures.md"
    md.write_text("\n".join(markdown_table(["paper", "what it shows", "ours"],
                                           ([f"Fig {r.figure}", r.shows, r.ours or "—"] for r in index.itertuples())))
                  + "\n")
    return [("paper_figures", [md], index)]


STEPS: tuple[Step, ...] = (
    Step("final_reward", _final_reward, makes=("table",)),
    Step("factorial", _factorial),
    Step("learning_speed", _learning_speed, makes=("speed",)),
    Step("finger_use", _finger_use, makes=("fingers",)),
    Step("joint_rhythm", _joint_rhythm),
    Step("hinge_stability", _hinge_stability, makes=("stability",)),
    Step("claim_inputs", _claim_inputs, needs=("table", "speed", "fingers", "stability"), makes=("claim_inputs",)),
    Step("claims", _claims, needs=("claim_inputs",)),
    Step("claims_over_seeds", _claims_over_seeds, needs=("claim_inputs",)),
    Step("table5", _table5),
    Step("pinned_parameters", _pinned_parameters),
    Step("per_hand", _per_hand, needs=("table",)),
    Step("learners", _learners),
    Step("across_objects", _across_objects),
    Step("out_vector", _out_vector),
    Step("to_watch", _to_watch),
    Step("paper_figures", _paper_figures, needs=("done",)),
)


def draw_all(runs: Runs, out_dir, window: int = 50, band: str = "std", formats=("png", "pdf"),
             pick="median", details: bool | str = True, quiet: bool = False) -> dict:
    """Write all tables and figures into ``out_dir``: the STEPS, in order.

    Returns {name: {"files": [Path, ...], "data": DataFrame}} — the data each figure draws.
    ``details``: which per-object figures (contacts, fingertips, joints, gates) — "all" (or True):
    every object; "paper": those of the paper's figures (selection.detail_figures); "none" (or
    False): none. ``paper_figures.md`` lists the paper's Figs 5–18 beside the files drawn for them.
    """
    which = details_level(details)   # a bad choice refused before anything is written
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    per_object, curriculum = across_objects.split_runs(runs)
    inputs = Inputs(everything=runs, runs=per_object, curriculum=curriculum, out_dir=out_dir, window=window,
                    band=band, formats=tuple(formats), pick=pick, which=which, quiet=quiet,
                    levels=rollout_levels(per_object))
    made = {"done"}
    for step in STEPS:
        missing = [n for n in step.needs if n not in made]
        assert not missing, f"step {step.name} needs {missing} before it"  # STEPS' order, not the input
        for name, files, data in step.run(inputs):
            inputs.done[name] = {"files": list(files), "data": data}
            if not quiet:
                for f in files:
                    print(f"analysis: wrote {f}")
        made.update(step.makes)
    if not quiet:
        n = sum(len(v["files"]) for v in inputs.done.values())
        print(f"analysis: {n} files in {out_dir} ({time.perf_counter() - t0:.1f} s)")
    return inputs.done
