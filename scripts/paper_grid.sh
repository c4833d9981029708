#!/usr/bin/env bash
# The paper's grid (Tables 3 and 4): both hands × 9 objects × 4 CPGs × seeds 0–4, 5000 trials each,
# as a resumable sweep that spans machines (scripts/sweep.sh says how), kept in results/paper_grid/ as
# copies in bins of 50 trials (EVERY; results/README.md says why).
#   scripts/paper_grid.sh                      # SEEDS, JOBS, PYTHON as for scripts/sweep.sh
#   SEEDS=0 HANDS=icub scripts/paper_grid.sh   # a part of the grid
#   PHYSICS=mujoco scripts/paper_grid.sh       # on MuJoCo: experiments paper_<hand>_mujoco, kept in
#                                              # results/paper_grid_mujoco/ (never the PyBullet grid's folders)
case ${PHYSICS:-pybullet} in
  pybullet) suffix=""; ref=results/paper_grid ;;
  mujoco) suffix="_mujoco"; ref=results/paper_grid_mujoco ;;
  *) echo "paper_grid: PHYSICS=$PHYSICS: use pybullet (the default) or mujoco" >&2; exit 2 ;;
esac
exps=()
for hand in ${HANDS:-dlr icub}; do exps+=("paper_$hand$suffix"); done
SEEDS=${SEEDS:-0 1 2 3 4} EVERY=${EVERY:-50} exec "$(dirname "$0")/sweep.sh" "$ref" "${exps[@]}"
