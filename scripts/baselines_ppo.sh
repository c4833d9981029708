#!/usr/bin/env bash
# The PPO baseline's runs (docs/baselines.md): both hands × small sphere and large cube on MuJoCo, seeds
# SEEDS (default 0 1 2), TRIALS each (default 5000), JOBS at a time (default 2). Needs the [baselines] extra.
#   scripts/baselines_ppo.sh [REF]      REF (default results/baselines/ppo): where finished runs are kept
# A finished run is copied into REF as soon as it ends (an interrupted sweep keeps it) and skipped when
# run again; an unfinished one starts again.
set -uo pipefail
cd "$(dirname "$0")/.."
REF=${1:-results/baselines/ppo}
PY=${PYTHON:-python}
OUT=${OUTPUT_DIR:-outputs}/baselines/ppo
jobs=()
for seed in ${SEEDS:-0 1 2}; do
  for hand in icub dlr; do
    for object in sphere_small cube_large; do
      name="hand=$hand,object=$object,seed=$seed"
      [ -f "$REF/$name/result.json" ] || [ -f "$OUT/$name/result.json" ] && continue
      rm -rf "$OUT/$name"
      jobs+=("$PY -m cpg_lab.baselines.ppo --out $OUT/$name --seed $seed --trials ${TRIALS:-5000} hand=$hand object=$object physics=mujoco && cp -r $OUT/$name $REF/")
    done
  done
done
mkdir -p "$REF"
printf '%s\n' "${jobs[@]}" | xargs -P "${JOBS:-2}" -I{} bash -c '{}'
exit 0
