"""The one writer of the analysis's Markdown tables (GitHub's pipe tables), and the CSV + Markdown pair a
table is written as: every .md table of docs/analysis.md comes out of ``table``, so all read alike."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

import pandas as pd


def row(cells: Iterable) -> str:
    """One line of a pipe table: the cells as given (already formatted text), '|' between them."""
    return "| " + " | ".join(str(c) for c in cells) + " |"


def table(header: Sequence, rows: Iterable[Iterable] = ()) -> list[str]:
    """A pipe table's lines: the header, the rule under it, a line per row."""
    return [row(header), "|" + "---|" * len(header), *(row(r) for r in rows)]


def write_csv_and_markdown(frame: pd.DataFrame, out_dir, stem: str, markdown: str) -> list[Path]:
    """<stem>.csv (4 decimals) and <stem>.md in out_dir."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv, md = out_dir / f"{stem}.csv", out_dir / f"{stem}.md"
    frame.to_csv(csv, index=False, float_format="%.4f")
    md.write_text(markdown)
    return [csv, md]
