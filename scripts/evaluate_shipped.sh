#!/usr/bin/env bash
# Every evaluation of the model card, on the validation split of ../shared/mocap, through the
# shipped ONNX models, written to public/models/eval/; then the card's table is regenerated.
# Two processes at a time, one thread each.
set -euo pipefail
cd "$(dirname "$0")/.."
MOCAP=${MOCAP:-../shared/mocap}
OUT=public/models/eval
# Online mode runs one window per frame: evaluated on at most this many clips per source.
ONLINE_CLIPS=${ONLINE_CLIPS:-12}
mkdir -p "$OUT"
ev() { .venv/bin/bodiffusion evaluate --mocap "$MOCAP" --split val --threads 1 "$@" > /dev/null 2>&1; }

(
  for s in 5 10 20 50; do ev --model public/models/bodiffusion.onnx --steps "$s" --mode offline --json "$OUT/diffusion_offline_$s.json"; done
  ev --model public/models/regression.onnx --mode offline --json "$OUT/regression_offline.json"
  ev --model standing --mode offline --json "$OUT/standing_offline.json"
) &
(
  for s in 5 10 20 50; do ev --model public/models/bodiffusion.onnx --steps "$s" --mode online --max-clips "$ONLINE_CLIPS" --json "$OUT/diffusion_online_$s.json"; done
  ev --model public/models/regression.onnx --mode online --max-clips "$ONLINE_CLIPS" --json "$OUT/regression_online.json"
  ev --model standing --mode online --max-clips "$ONLINE_CLIPS" --json "$OUT/standing_online.json"
) &
wait
.venv/bin/bodiffusion card --evals "$OUT" --card public/models/MODEL_CARD.md
