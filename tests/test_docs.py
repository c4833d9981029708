"""The repository stands on its own: every relative link in its Markdown resolves, no tracked text
cites a document the repository does not contain (a contract outside it, a numbered tracker entry), and
the tables docs/reproduction.md quotes from the committed analysis are the committed ones."""
from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import CONF, REPRODUCTION, ROOT, reproduction_prose

LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")
OUTSIDE = re.compile(r"\bSPEC\b|\b[Ii]ssues? ?#?\d+")


def tracked(*patterns: str) -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "-z", *patterns], cwd=ROOT, capture_output=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [ROOT / p for p in out.stdout.decode().split("\0") if p]


def relative_links(text: str) -> list[str]:
    return [t for t in LINK.findall(text) if not re.match(r"[a-z][a-z0-9+.-]*:", t)]


def test_relative_links_are_parsed():
    text = "see [a](docs/a.md), [b](../x/b.png#top), [c](https://example.org/c) and [d](mailto:d@e)"
    assert relative_links(text) == ["docs/a.md", "../x/b.png"]


def test_every_relative_link_in_the_markdown_resolves():
    missing = [f"{md.relative_to(ROOT)} -> {target}"
               for md in tracked("*.md") for target in relative_links(md.read_text(encoding="utf-8"))
               if not (md.parent / target).exists()]
    assert not missing, "links to nothing:\n" + "\n".join(missing)


def test_nothing_cites_a_document_outside_the_repository():
    assert OUTSIDE.search("as SPEC §3 says") and OUTSIDE.search("fixed in issue 12")
    assert not OUTSIDE.search("Eq. 13 of the paper (Sect. 3); docs/physics.md")
    hits = []
    for path in tracked("*.py", "*.md", "*.yaml", "*.toml", "*.sh", "*.ipynb", "*.txt", ".ci/*"):
        if path.relative_to(ROOT).as_posix().startswith("results/") \
                or path == Path(__file__).resolve():
            continue
        for n, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if OUTSIDE.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()[:100]}")
    assert not hits, "cites what the repository does not hold:\n" + "\n".join(hits)


FIGURES = ROOT / "results" / "paper_grid_figures"


def doc_section(doc: str, heading: str) -> str:
    """The text of `heading`'s section of a Markdown doc, up to the next heading of its level or above."""
    start = doc.index(heading)
    body = doc.index("\n", start)
    level = len(heading) - len(heading.lstrip("#"))
    end = re.search(r"^#{1,%d} " % level, doc[body:], flags=re.M)
    return doc[start:body + end.start()] if end else doc[start:]


TURN_SECTION, RAD_SECTION = "## The calibrated grid in turns", "## The calibrated grid in radians"
PAPER_GRID = {"PyBullet": ("paper_dlr", "paper_icub"), "MuJoCo": ("paper_dlr_mujoco", "paper_icub_mujoco")}


@pytest.mark.parametrize("engine, folder, heading", [
    ("MuJoCo", "paper_grid_rad_mujoco", RAD_SECTION), ("PyBullet", "paper_grid_rad", RAD_SECTION),
    ("MuJoCo", "paper_grid_mujoco", TURN_SECTION), ("PyBullet", "paper_grid", TURN_SECTION)])
def test_reproduction_md_status_row_is_what_grid_cost_reads_from_the_committed_runs(engine, folder, heading):
    args = [str(ROOT / "results" / folder), "--seeds", "5", "--markdown", engine, "--experiments", *PAPER_GRID[engine]]
    p = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "grid_cost.py"), *args],
                       capture_output=True, text=True, check=True)
    row = p.stdout.strip()
    doc = doc_section(REPRODUCTION.read_text(encoding="utf-8"), heading)
    assert row in doc.splitlines(), (
        f"docs/reproduction.md's {engine} status row under {heading!r} is not the committed runs' — "
        f"`python benchmarks/grid_cost.py {' '.join(args[1:])}` on results/{folder} prints:\n{row}")
    finished, total = map(int, re.match(r"\| \w+ \| (\d+) of (\d+) \|", row).groups())
    left = re.search(rf"{engine}'s other (\d+)\s+runs", doc)
    assert (left is None) == (finished == total), "the runs still to make are named while some are, and only then"
    assert left is None or int(left.group(1)) == total - finished


def first_table_after(text: str, marker: str) -> list[str]:
    """The lines of the first Markdown table at or after `marker`."""
    lines = text[text.index(marker):].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    end = next((i for i in range(start, len(lines)) if not lines[i].startswith("|")), len(lines))
    return lines[start:end]


def test_doc_section_ends_at_the_next_heading_of_its_level():
    text = "# Doc\n## A\na\n### A.1\nb\n## B\nc"
    assert doc_section(text, "## A") == "## A\na\n### A.1\nb\n"
    assert doc_section(text, "### A.1") == "### A.1\nb\n" and doc_section(text, "## B") == "## B\nc"


def test_first_table_after_stops_at_the_table_end():
    text = "intro\nTable:\n\n| a |\n|---|\n| 1 |\n\n| other |"
    assert first_table_after(text, "Table:") == ["| a |", "|---|", "| 1 |"]


TURN_FIGURES = ROOT / "results" / "paper_grid_turn_figures"


@pytest.mark.parametrize("doc_marker, generated, generated_marker", [
    ("iCub (paper's Table 3):", FIGURES / "final_reward.md", "### iCub — mujoco"),
    ("DLR/HIT II (paper's Table 4):", FIGURES / "final_reward.md", "### DLR/HIT II — mujoco"),
    ("iCub on PyBullet (paper's Table 3):", FIGURES / "final_reward.md", "### iCub — pybullet"),
    ("DLR/HIT II on PyBullet (paper's Table 4):", FIGURES / "final_reward.md", "### DLR/HIT II — pybullet"),
    ("| # | check | pybullet | mujoco |", FIGURES / "claims_over_seeds.md", "### The checks at each level of engine"),
    ("| sphere | source (seeds) |", FIGURES / "table5.md", "Over seeds:"),
    ("## At a glance", TURN_FIGURES / "claims_over_seeds.md", "### The checks at each level of engine, reward_unit"),
    ("**What the learning rate alone changed, on MuJoCo**", TURN_FIGURES / "reward_scale.md", "Our final rewards"),
    ("iCub in turns on MuJoCo (paper's Table 3):", TURN_FIGURES / "final_reward.md", "### iCub — mujoco, reward in turn"),
    ("DLR/HIT II in turns on MuJoCo (paper's Table 4):", TURN_FIGURES / "final_reward.md",
     "### DLR/HIT II — mujoco, reward in turn"),
])
def test_reproduction_md_quotes_the_committed_tables(doc_marker, generated, generated_marker):
    doc = REPRODUCTION.read_text(encoding="utf-8")
    committed = generated.read_text(encoding="utf-8")
    assert first_table_after(doc, doc_marker) == first_table_after(committed, generated_marker), (
        f"docs/reproduction.md's table after {doc_marker!r} is not {generated.name}'s: copy it again")


def test_reproduction_md_leads_with_the_claims_table():
    doc = REPRODUCTION.read_text(encoding="utf-8")
    assert first_table_after(doc, "# Reproduction") == first_table_after(doc, "## At a glance")


def test_reproduction_md_table5_prose_reads_the_committed_swings():
    """The Table 5 prose's swing lengths, per engine and sphere, and their durations and frequencies
    (samples × the 10 ms control step), are table5.csv's."""
    import pandas as pd
    t = pd.read_csv(FIGURES / "table5.csv")
    t = t[t["source"] == "run"]
    doc = reproduction_prose()

    def span(lo, hi, fmt="d"):
        a, b = format(lo, fmt), format(hi, fmt)
        return a if a == b else f"{a}–{b}"

    for engine, name in (("pybullet", "PyBullet"), ("mujoco", "MuJoCo")):
        n = t[t["engine"] == engine].groupby("size")["samples_per_swing"]
        lo, hi = n.min(), n.max()
        sizes = [span(lo[s], hi[s]) for s in ("small", "medium", "large")]
        every = t.loc[t["engine"] == engine, "samples_per_swing"]
        seconds = span(every.min() / 100, every.max() / 100, ".2f")
        hz = span(100 / every.max(), 100 / every.min(), ".1f")
        said = re.search(rf"on {name} (\S+)(?: samples on the small sphere)?, (\S+)(?: on the medium)? and (\S+)"
                         rf"(?: on the large)? \(([\d.–]+) s, ([\d.–]+) Hz\)", doc)
        assert said, f"docs/reproduction.md's Table 5 prose names no swing lengths on {name}"
        assert list(said.groups()) == [*sizes, seconds, hz], f"{name}: table5.csv gives {sizes}, {seconds} s, {hz} Hz"


def cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def test_reproduction_md_pinned_shares_are_the_committed_ones():
    """Each column of the doc's pinned-parameter table is one engine's pinned_parameters.csv (the
    calibrated grid's for MuJoCo and PyBullet, the free-hinge grid's), share and run count."""
    import pandas as pd
    table = first_table_after(REPRODUCTION.read_text(encoding="utf-8"), "| hand | CPG | MuJoCo, calibrated")
    header, rows = cells(table[0]), [cells(r) for r in table[2:]]
    sources = {"MuJoCo": (FIGURES, "mujoco"), "PyBullet": (FIGURES, "pybullet"),
               "free hinge": (ROOT / "results" / "free_hinge_figures", "pybullet")}
    hands = {"iCub": "icub", "DLR/HIT II": "dlr", "DLR": "dlr"}
    assert len(header) == 2 + len(sources) and rows
    for col, name in enumerate(header[2:], 2):
        folder, engine = next(v for k, v in sources.items() if name.startswith(k))
        csv = pd.read_csv(folder / "pinned_parameters.csv")
        csv = csv[csv["engine"] == engine].set_index(["hand", "cpg"])
        runs = {hands[h]: int(n) for h, n in re.findall(r"(iCub|DLR) (\d+)", name)}
        for row in rows:
            key = (hands[row[0]], row[1])
            assert row[col] == f"{csv.loc[key, 'pinned']:.2f}", f"{name}, {row[0]} {row[1]}: copy the csv again"
            n = runs.get(key[0]) or int(re.search(r"(\d+) runs", name).group(1))
            assert n == csv.loc[key, "n_runs"], f"{name}: {row[0]} {row[1]} has {csv.loc[key, 'n_runs']} runs"


def test_reproduction_md_pinned_shares_per_unit_are_the_committed_ones():
    """Each column of the doc's pinned-parameter table per unit ("MuJoCo, turn") is that engine and
    unit's row of the reading in turns' pinned_parameters.csv, 45 runs a cell."""
    import pandas as pd
    table = first_table_after(REPRODUCTION.read_text(encoding="utf-8"), "| hand | CPG | MuJoCo, turn")
    header, rows = cells(table[0]), [cells(r) for r in table[2:]]
    csv = pd.read_csv(TURN_FIGURES / "pinned_parameters.csv")
    hands = {"iCub": "icub", "DLR/HIT II": "dlr"}
    assert len(rows) == 8
    for col, name in enumerate(header[2:], 2):
        engine, unit = (w.strip().lower() for w in name.split(","))
        at = csv[(csv["engine"] == engine) & (csv["reward_unit"] == unit)].set_index(["hand", "cpg"])
        for row in rows:
            key = (hands[row[0]], row[1])
            assert row[col] == f"{at.loc[key, 'pinned']:.2f}", f"{name}, {row[0]} {row[1]}: copy the csv again"
            assert at.loc[key, "n_runs"] == 45


def test_reproduction_md_falls_in_turns_are_the_committed_count():
    import pandas as pd
    falls = pd.read_csv(ROOT / "results" / "falls.csv").set_index("experiment")
    said = re.search(r"None of the (\d+) MuJoCo runs in turns nor of the (\d+) PyBullet ones", reproduction_prose())
    assert said, "docs/reproduction.md no longer counts the falls of the grids in turns"
    assert int(said.group(1)) == falls.loc["paper_grid_mujoco", "counted"]
    assert int(said.group(2)) == falls.loc["paper_grid", "counted"], "count the falls again (analysis.falls)"
    assert falls.loc[["paper_grid_mujoco", "paper_grid"], "fell"].sum() == 0


def runs_the_tables_read():
    """Per engine, the runs final_reward.csv counts (the seeds of every cell summed)."""
    import pandas as pd
    return pd.read_csv(FIGURES / "final_reward.csv").groupby("engine")["n"].sum()


def test_reproduction_md_counts_the_runs_the_committed_tables_read():
    """The runs the doc says its tables read, per engine, are the runs final_reward.csv counts."""
    doc = reproduction_prose()
    n = runs_the_tables_read()
    said = {"mujoco": [re.search(r"reads MuJoCo's complete grid \((\d+) runs", doc),
                       re.search(r"None of the (\d+) MuJoCo runs", doc)],
            "pybullet": [re.search(r"and PyBullet's (\d+) \(", doc), re.search(r"nor the (\d+) PyBullet ones", doc)]}
    for engine, matches in said.items():
        assert all(matches), f"docs/reproduction.md no longer says how many {engine} runs it reads"
        assert {int(m.group(1)) for m in matches} == {n[engine]}, f"{engine}: the tables read {n[engine]} runs"


def test_reproduction_md_falls_are_the_committed_count():
    """The doc's falls are results/falls.csv's (`python -m analysis.falls --csv results/falls.csv`),
    counted on the runs the committed tables read."""
    import pandas as pd
    from analysis.falls import TOTAL
    doc = reproduction_prose()
    falls = pd.read_csv(ROOT / "results" / "falls.csv").set_index("experiment")
    n = runs_the_tables_read()
    for folder, engine in (("paper_grid_rad_mujoco", "mujoco"), ("paper_grid_rad", "pybullet")):
        assert falls.loc[folder, "counted"] == n[engine], f"falls.csv counted {folder} on other runs than the tables"
    said = re.search(r"None of the (\d+) MuJoCo runs nor the (\d+) PyBullet ones", doc)
    assert said and falls.loc[["paper_grid_rad_mujoco", "paper_grid_rad"], "fell"].sum() == 0
    total = re.search(r"Over every committed run, (\d+) of (\d+) fell", doc)
    every = falls.loc[TOTAL]
    assert total and (int(total.group(1)), int(total.group(2))) == (every["fell"], every["counted"])


def test_falls_csv_counts_every_committed_run_folder():
    """falls.csv was counted on the run folders committed now: one row per experiment folder under
    the committed roots holding runs, with as many runs as the folder holds (a run committed after the
    count makes it stale: `python -m analysis.falls --csv results/falls.csv`)."""
    import pandas as pd
    from analysis.falls import ROOTS, TOTAL
    from analysis.loading import find_run_dirs
    falls = pd.read_csv(ROOT / "results" / "falls.csv").set_index("experiment").drop(TOTAL)
    committed = {d.name: len(find_run_dirs([d])) for root in ROOTS for d in root.iterdir() if d.is_dir()}
    committed = {name: n for name, n in committed.items() if n}
    assert falls["runs"].to_dict() == committed, "falls.csv is not the committed runs' count: count them again"


def sweep_runs(experiment: str) -> int:
    """How many runs `+experiment=<experiment> -m` makes: the product of the value lists its file
    gives the sweeper."""
    from omegaconf import OmegaConf
    params = OmegaConf.load(CONF / "experiment" / f"{experiment}.yaml").hydra.sweeper.params
    return math.prod(len(str(v).split(",")) for v in params.values())


def test_reproduction_md_factorial_status_is_the_committed_runs():
    """The PyBullet factorial's status in docs/reproduction.md (§1 of "Beyond the paper") is the number
    of its finished runs committed under results/opposition_vs_size: "N of its M runs are
    committed" (M the experiment's sweep) while it is under way, and no such line once all M are."""
    folder = ROOT / "results" / "opposition_vs_size"
    finished, total = len(list(folder.rglob("result.json"))), sweep_runs("opposition_vs_size")
    said = re.search(r"(\d+) of its (\d+) runs are committed in `results/opposition_vs_size/`",
                     reproduction_prose())
    if said is None:
        assert finished == total, (
            f"the doc reads the factorial as complete, but {finished} of {total} runs are committed")
    else:
        assert (int(said.group(1)), int(said.group(2))) == (finished, total), (
            f"docs/reproduction.md says {said.group(1)} of {said.group(2)} of the factorial's runs are committed; "
            f"{finished} of {total} are")


BEYOND = ROOT / "results" / "beyond_figures"
FACTORIALS = {   # the doc's name for each size × opposition factorial: its pooled-table row, its committed tables
    "MuJoCo": ("MuJoCo, calibrated hinge", BEYOND / "opposition_vs_size_mujoco"),
    "PyBullet": ("PyBullet, calibrated hinge", BEYOND / "opposition_vs_size"),
    "the free hinge": ("PyBullet, free hinge", BEYOND),
}


def test_reproduction_md_factorial_rows_and_answers_are_the_committed_tables():
    """Each factorial's row of the doc's pooled table is the pooled row of its committed factorial.md,
    and the answer the doc gives it ("**On MuJoCo: size, not opposition**") is the one that file
    states, `analysis.factorial.verdict` of its factorial.csv. A factorial with no committed tables
    yet is one the doc still reports under way."""
    import pandas as pd
    from analysis import factorial as fx
    text, prose = REPRODUCTION.read_text(encoding="utf-8"), reproduction_prose()
    rows = [cells(r) for r in first_table_after(text, "| pooled over the six blocks |")[2:]]
    for where, (label, folder) in FACTORIALS.items():
        row = [r for r in rows if r[0].startswith(label)]
        if not (folder / "factorial.md").is_file():
            assert not row and re.search(r"\d+ of its \d+ runs are committed", prose), (
                f"{folder.relative_to(ROOT)} has no factorial.md, yet the doc reports {where}'s factorial")
            continue
        md = (folder / "factorial.md").read_text(encoding="utf-8")
        pooled = next(cells(r) for r in first_table_after(md, "Final reward per cell") if r.startswith("| pooled |"))
        assert len(row) == 1, f"the doc's pooled table has no single row for {where}'s factorial"
        assert row[0][1:] == [re.sub(r" \(n=\d+\)$", "", c) for c in pooled[2:]], (
            f"docs/reproduction.md's pooled row for {where} is not {folder.relative_to(ROOT)}/factorial.md's")
        n = re.search(r"n=(\d+) each", row[0][0])
        assert n is None or all(c.endswith(f"(n={n.group(1)})") for c in pooled[2:]), f"{where}: n is not {n}"
        answer = fx.verdict(pd.read_csv(folder / "factorial.csv"))
        assert f"`analysis.factorial.verdict`: **{answer}**." in md, f"{folder} factorial.md: draw it again"
        assert f"**On {where}: {answer}" in prose, (
            f"docs/reproduction.md does not give {where}'s factorial the rule's answer, {answer!r}")


GAP = re.compile(r"gap the two factors make, on (\w+): the real DLR/HIT II averages ([\d.]+) on the same six "
                 r"blocks \(the grid, 5 seeds\) against the real iCub's ([\d.]+), a ([\d.]+)× gap; the iCub "
                 r"model made DLR-sized with a fixed thumb gives ([\d.]+)× \(([\d.]+) → ([\d.]+)\): about "
                 r"(\d+)% of the gap on a log scale")


def test_reproduction_md_gap_shares_are_the_committed_grid_and_factorial():
    """"How much of the real hands' gap the two factors make" on each calibrated engine: the real hands'
    means over the factorial's six object × CPG blocks are the committed grid's (result.json's final
    rewards, every seed), the model's are the factorial's pooled cells, and the share is the log ratio."""
    import pandas as pd
    from analysis import factorial as fx
    from cpg_lab.records import read_result
    grids = {"MuJoCo": "paper_grid_rad_mujoco", "PyBullet": "paper_grid_rad"}
    found = GAP.findall(reproduction_prose())
    assert "MuJoCo" in {f[0] for f in found}, "the doc's gap-share sentence for MuJoCo is not found"
    for engine, dlr, icub, gap, model_gap, model_icub, model_dlr, share in found:
        table = pd.read_csv(FACTORIALS[engine][1] / "factorial.csv")
        cell_rows = table[table["kind"] == "cell"]
        blocks = cell_rows[cell_rows["object"] != fx.POOLED][["object", "cpg"]].drop_duplicates()
        assert len(blocks) == 6
        real = {}
        for hand in ("dlr", "icub"):
            means = []
            for obj, cpg in blocks.itertuples(index=False):
                runs = list((ROOT / "results" / grids[engine]).glob(
                    f"paper_{hand}*/cpg={cpg},object={obj},seed=*/result.json"))
                assert len(runs) == 5, (engine, hand, obj, cpg)
                means.append(sum(read_result(r.parent)["final_reward"] for r in runs) / 5)
            real[hand] = sum(means) / 6
        assert (dlr, icub) == (f"{real['dlr']:.2f}", f"{real['icub']:.2f}"), engine
        pooled = cell_rows[cell_rows["object"] == fx.POOLED].set_index(["hand_scale", "opposition"])
        m_icub, m_dlr = pooled.loc[(1.0, "active"), "mean"], pooled.loc[(fx.DLR_OVER_ICUB, "fixed"), "mean"]
        assert (model_icub, model_dlr) == (f"{m_icub:.2f}", f"{m_dlr:.2f}"), engine
        assert (gap, model_gap) == (f"{real['icub'] / real['dlr']:.1f}", f"{m_icub / m_dlr:.1f}"), engine
        assert int(share) == round(100 * math.log(m_icub / m_dlr) / math.log(real["icub"] / real["dlr"])), engine
