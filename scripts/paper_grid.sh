#!/usr/bin/env bash
# The paper's grid (Tables 3 and 4): both hands × 9 objects × 4 CPGs × seeds 0–2, 5000 trials each,
# on all cores (joblib). Resumable: run it again and it skips finished runs and continues interrupted
# ones from their checkpoints. Seed by seed, so that a partial grid already covers every cell.
# A sweep that fails (one of its runs stopped with an error) is reported and the next one still runs.
#
# Across machines: finished runs committed as small copies under analysis/reference/paper_grid/ are
# first restored into outputs/multirun/ (where no run folder is yet), so that their sweep skips them;
# after each sweep its finished runs are copied small into analysis/reference/paper_grid/ — commit
# that folder before the session ends (docs/reproduction.md).
#   scripts/paper_grid.sh                      # JOBS=2 by default; PYTHON=.venv/bin/python to choose the interpreter
#   SEEDS=0 HANDS=icub scripts/paper_grid.sh   # a part of the grid
set -uo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
REF=analysis/reference/paper_grid
failed=0
[ -d "$REF" ] && "$PY" -m analysis.downsample --restore "$REF" --to outputs/multirun
for seed in ${SEEDS:-0 1 2}; do
  for hand in ${HANDS:-dlr icub}; do
    "$PY" run.py +experiment=paper_$hand -m seed=$seed hydra/launcher=joblib hydra.launcher.n_jobs=${JOBS:-2} \
      || { echo "paper_grid: the $hand sweep of seed $seed failed (see its run.log files); going on" >&2; failed=1; }
    "$PY" -m analysis.downsample outputs/multirun/paper_$hand --to "$REF"
  done
done
exit $failed
