"""cpg_lab analysis: run folders -> tidy pandas frames -> the paper's tables and figures.

    import analysis
    runs = analysis.load_runs(["outputs/multirun/paper_icub"])
    runs.runs, runs.trials, runs.rollouts          # tidy frames
    analysis.final_reward_table(runs)              # Tables 3/4 (with the paper's values)
    analysis.draw_all(runs, "outputs/.../figures") # every figure (PNG + PDF) and table

Command line: ``python -m analysis PATH... [--out DIR]``. See docs/analysis.md.
"""

from .figures import gates, rewards, rollouts
from .keys import KEYS
from .loading import SLOTS, NoRunsError, Runs, final_reward, find_run_dirs, load_runs
from .report import draw_all
from .tables import final_reward_table, to_markdown

__all__ = ["KEYS", "SLOTS", "NoRunsError", "Runs", "draw_all", "final_reward", "final_reward_table",
           "find_run_dirs", "gates", "load_runs", "rewards", "rollouts", "to_markdown"]
