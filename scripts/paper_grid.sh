#!/usr/bin/env bash
# The paper's grid (Tables 3 and 4): both hands × 9 objects × 4 CPGs × seeds 0–4, 5000 trials each,
# as a resumable sweep that spans machines (scripts/sweep.sh says how), kept in analysis/reference/paper_grid/.
#   scripts/paper_grid.sh                      # SEEDS, JOBS, PYTHON as for scripts/sweep.sh
#   SEEDS=0 HANDS=icub scripts/paper_grid.sh   # a part of the grid
exps=()
for hand in ${HANDS:-dlr icub}; do exps+=("paper_$hand"); done
SEEDS=${SEEDS:-0 1 2 3 4} exec "$(dirname "$0")/sweep.sh" analysis/reference/paper_grid "${exps[@]}"
