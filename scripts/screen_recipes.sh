#!/usr/bin/env bash
# Screening of training recipes on the validation subset of REFERENCE.md §4's probe (4 clips per
# source; offline whole clips, online their first 6 s) at the page's live budget (5 DDIM steps,
# one sample), beside the shipped regression: `scripts/screen_recipes.sh NAME=CHECKPOINT …`
# writes public/models/eval/recipes/NAME_{offline,online}.json. One process, one thread.
set -euo pipefail
cd "$(dirname "$0")/.."
MOCAP=${MOCAP:-../shared/mocap}
OUT=public/models/eval/recipes
STEPS=${STEPS:-5}
mkdir -p "$OUT"
ev() { .venv/bin/bodiffusion evaluate --mocap "$MOCAP" --split val --threads 1 --max-clips 4 "$@" > /dev/null 2>&1; }
for spec in "$@"; do
  name=${spec%%=*} model=${spec#*=}
  steps=(--steps "$STEPS")  # ignored by the regression and the standing body
  ev --model "$model" "${steps[@]}" --mode offline --json "$OUT/${name}_offline.json"
  ev --model "$model" "${steps[@]}" --mode online --clip-seconds 6 --json "$OUT/${name}_online.json"
done
