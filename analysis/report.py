"""draw_all: every table and figure of the analysis, into one folder."""

from __future__ import annotations

import time
from pathlib import Path

import pandas as pd

from . import across_objects, claims, factorial, learning_speed, tables
from .animation import animate_rollout
from .figures import gates as fg
from .figures import learners as fl
from .figures import rewards as fr
from .figures import rollouts as fro
from .figures.common import detail_figures, details_level, save, slug
from .loading import Runs, cpg_key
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


def paper_figure_index(runs: Runs, done: dict) -> pd.DataFrame:
    """The paper's result figures (Figs 5–18) beside the files of ours that redraw them (``done``:
    draw_all's {name: {"files": ...}}): one row per paper figure, ``ours`` empty where none was drawn."""
    rows = []
    for f in PAPER_FIGURES:
        ours = [p.name for hand in runs.hands if paper_hand(hand) == f.hand
                for p in done.get(slug(f.kind, hand, f.object), {}).get("files", [])]
        rows.append({"figure": f.number, "shows": f.shows, "ours": ", ".join(ours)})
    return pd.DataFrame(rows)


def _gif_run(runs: Runs):
    """The run to animate: among runs with a rollout, finished ones first, CPG-H first, then the
    highest final reward."""
    r = runs.runs[runs.runs["n_rollouts"] > 0]
    if r.empty:
        return None
    r = r.assign(_f=r["finished"].astype(int), _h=(r["cpg"].map(cpg_key) == "H").astype(int))
    return r.sort_values(["_f", "_h", "final_reward"], ascending=False).iloc[0]["run"]


def draw_all(runs: Runs, out_dir, window: int = 50, band: str = "std", formats=("png", "pdf"),
             pick="median", gif: bool = True, details: bool | str = True, quiet: bool = False) -> dict:
    """Write all tables and figures into ``out_dir``.

    Returns {name: {"files": [Path, ...], "data": DataFrame}} — the data each figure draws.
    ``details``: which per-object figures (contacts, fingertips, joints, gates) — "all" (or True):
    every object; "paper": those of the paper's figures (figures.common.detail_figures); "none" (or
    False): none. ``paper_figures.md`` lists the paper's Figs 5–18 beside the files drawn for them.
    """
    which = details_level(details)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    done: dict = {}
    t0 = time.perf_counter()

    def put(name, files, data):
        done[name] = {"files": list(files), "data": data}
        if not quiet:
            for f in files:
                print(f"analysis: wrote {f}")

    everything = runs   # runs trained across objects: only their own figures (the end); the rest per object
    runs, curriculum = across_objects.split_runs(runs)
    table = tables.final_reward_table(runs)
    put("final_reward_table", tables.write_tables(table, out_dir), table)
    for name, files, data in factorial.draw_factorial(runs, out_dir, formats):  # size × opposition
        put(name, files, data)
    for name, files, data in learning_speed.draw_learning_speed(runs, out_dir, window):  # claim 4
        put(name, files, data)
    fingers = fro.finger_use_data(runs)
    if len(fingers):
        csv = out_dir / "finger_use.csv"
        fingers.to_csv(csv, index=False, float_format="%.4f")
        put("finger_use", [csv], fingers)
    rhythms = fro.joint_rhythm_data(runs)
    if len(rhythms):
        csv = out_dir / "joint_rhythm.csv"
        rhythms.to_csv(csv, index=False, float_format="%.4f")
        put("joint_rhythm", [csv], rhythms)
    speed = {k: done[k]["data"] if k in done else None for k in ("learning_speed", "gate_mixtures")}
    for name, files, data in claims.draw_claims(table, out_dir, speed["learning_speed"],
                                                speed["gate_mixtures"], fingers):  # the paper's claims 1–4 (docs/reproduction.md)
        put(name, files, data)
    for hand in runs.hands:
        if (table["hand"] == hand).any():
            fig = tables.plot_final_reward_heatmap(table, hand)
            put(f"final_reward_{hand}", save(fig, out_dir, slug("final_reward", hand), formats),
                table[table["hand"] == hand])
        d = fr.reward_curve_data(runs, hand, window, band)
        fig = fr.plot_reward_curves(d, hand, window, band, runs.runs[runs.runs["hand"] == hand])
        put(f"reward_curves_{hand}", save(fig, out_dir, slug("reward_curves", hand), formats), d)

        for kind, obj, _numbers in detail_figures(runs.runs, hand, which):
            d, fig = detail_figure(runs, hand, kind, obj, window, pick)
            if fig is not None:
                name = slug(kind, hand, obj)
                put(name, save(fig, out_dir, name, formats), d)

    for name, files, data in fl.draw_learners(runs, out_dir, window, band, formats):  # several learners
        put(name, files, data)
    if len(curriculum.runs):
        for name, files, data in across_objects.draw_across_objects(everything, out_dir, formats, band):
            put(name, files, data)

    d = fro.out_vector_data(runs, pick=pick)
    if (d["source"] == "run").any():
        csv = out_dir / "out_vector.csv"
        fro.out_vector_wide(d).to_csv(csv, index=False, float_format="%.4f")
        put("out_vector", [csv, *save(fro.plot_out_vector(d), out_dir, "out_vector", formats)], d)

    if gif:
        run = _gif_run(runs)
        if run is None:
            if not quiet:
                print("analysis: GIF skipped: no run has a rollout")
        else:
            p = animate_rollout(runs, run, out_dir / f"{slug('rollout', run)}.gif", quiet=quiet)
            if p is not None:
                put("animation", [p], pd.DataFrame({"run": [run]}))
    index = paper_figure_index(runs, done)
    if (index["ours"] != "").any():
        md = out_dir / "paper_figures.md"
        md.write_text("| paper | what it shows | ours |\n|---|---|---|\n" + "".join(
            f"| Fig {r.figure} | {r.shows} | {r.ours or '—'} |\n" for r in index.itertuples()))
        put("paper_figures", [md], index)
    if not quiet:
        n = sum(len(v["files"]) for v in done.values())
        print(f"analysis: {n} files in {out_dir} ({time.perf_counter() - t0:.1f} s)")
    return done
