#!/usr/bin/env bash
# A resumable sweep of experiments, seed by seed, on all cores (joblib), that spans machines.
#   scripts/sweep.sh REF EXPERIMENT...       e.g. scripts/sweep.sh results/paper_grid paper_dlr paper_icub
#   SEEDS="0 1 2" (default)  JOBS=2 (default)  PYTHON=.venv/bin/python (default: python)
#   OUTPUT_DIR=outputs (default; paths.output_dir: the sweeps go to OUTPUT_DIR/multirun/<experiment>)
#   EVERY=25 (default): trials per row of the small copies in REF (python -m analysis.downsample --every)
# Seed by seed (`-m seed=S` overrides the experiment's seed list), so that a partial sweep already
# covers every cell. Run it again and it skips finished runs and continues interrupted ones from their
# checkpoints. A sweep that fails (one of its runs stopped with an error) is reported and the next one
# still runs; a run whose physics diverged is listed by its failed.txt (its sweep's other runs go on),
# and the script then exits 1.
#
# Across machines: finished runs committed as small copies under REF/<experiment>/ are first restored
# into OUTPUT_DIR/multirun/ (where no run folder is yet), so that their sweep skips them; after each sweep
# its finished runs are copied small into REF (python -m analysis.downsample) — commit REF before the
# machine goes. Going in the middle of a sweep, keep what has finished with
#   python -m analysis.downsample OUTPUT_DIR/multirun/<experiment> --to REF     (unfinished runs are not copied)
set -uo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: scripts/sweep.sh REF EXPERIMENT... (e.g. results/paper_grid paper_dlr)" >&2; exit 2; }
REF=$1; shift
for exp in "$@"; do
  [ -f "conf/experiment/$exp.yaml" ] || { echo "sweep: no experiment '$exp' (conf/experiment/$exp.yaml)" >&2; exit 2; }
done
PY=${PYTHON:-python}
OUT=${OUTPUT_DIR:-outputs}
failed=0
[ -d "$REF" ] && "$PY" -m analysis.downsample --restore "$REF" --to "$OUT/multirun"
for seed in ${SEEDS:-0 1 2}; do
  for exp in "$@"; do
    "$PY" run.py +experiment=$exp -m seed=$seed paths.output_dir="$OUT" hydra/launcher=joblib hydra.launcher.n_jobs=${JOBS:-2} \
      || { echo "sweep: the $exp sweep of seed $seed failed (see its run.log files); going on" >&2; failed=1; }
    # A run whose physics diverged does not stop the sweep (run.py); its failed.txt holds the one line.
    while IFS= read -r f; do
      echo "sweep: $(dirname "$f") stopped: $(cat "$f")" >&2; failed=1
    done < <(find "$OUT/multirun/$exp" -name failed.txt 2>/dev/null | sort)
    "$PY" -m analysis.downsample "$OUT/multirun/$exp" --to "$REF" --every "${EVERY:-25}"
  done
done
exit $failed
