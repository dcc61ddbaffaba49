#!/usr/bin/env bash
# Every evaluation of the model card, on the validation split of ../shared/mocap, through the
# shipped ONNX models, written to public/models/eval/; then the card's table is regenerated.
# Two processes at a time, one thread each (about 45 min on the 2-core machine, other work beside).
set -euo pipefail
cd "$(dirname "$0")/.."
MOCAP=${MOCAP:-../shared/mocap}
OUT=public/models/eval
# Offline: every validation clip (OFFLINE_CLIPS=N keeps N per source, for a quicker look). Online
# mode has a window per frame, too slow on this CPU for the whole split: clips evenly spread over
# each source, only their start.
OFFLINE_CLIPS=${OFFLINE_CLIPS:-}
ONLINE_CLIPS=${ONLINE_CLIPS:-4}
ONLINE_SECONDS=${ONLINE_SECONDS:-6}
mkdir -p "$OUT"
ev() { .venv/bin/bodiffusion evaluate --mocap "$MOCAP" --split val --threads 1 "$@" > /dev/null 2>&1; }

off() { ev --mode offline ${OFFLINE_CLIPS:+--max-clips "$OFFLINE_CLIPS"} "$@"; }
on() { ev --mode online --max-clips "$ONLINE_CLIPS" --clip-seconds "$ONLINE_SECONDS" "$@"; }
(
  off --model standing --json "$OUT/standing_offline.json"
  off --model public/models/regression.onnx --json "$OUT/regression_offline.json"
  for s in 5 10 20 50; do off --model public/models/bodiffusion.onnx --steps "$s" --json "$OUT/diffusion_offline_$s.json"; done
  for s in 5 10; do off --model public/models/bodiffusion.onnx --steps "$s" --samples 4 --json "$OUT/diffusion_offline_${s}_mean4.json"; done
  # As the page shows it: the head and wrists put at their tracking (--reach).
  off --model public/models/regression.onnx --reach --json "$OUT/regression_offline_reach.json"
  off --model public/models/bodiffusion.onnx --steps 5 --samples 4 --reach --json "$OUT/diffusion_offline_5_mean4_reach.json"
) &
(
  on --model standing --json "$OUT/standing_online.json"
  on --model public/models/regression.onnx --json "$OUT/regression_online.json"
  for s in 5 10 20 50; do on --model public/models/bodiffusion.onnx --steps "$s" --json "$OUT/diffusion_online_$s.json"; done
  on --model public/models/bodiffusion.onnx --steps 5 --noise per-window --json "$OUT/diffusion_online_5_per_window.json"
  on --model public/models/bodiffusion.onnx --steps 5 --samples 4 --json "$OUT/diffusion_online_5_mean4.json"
  on --model public/models/regression.onnx --smoothing one-euro --json "$OUT/regression_online_one_euro.json"
  on --model public/models/bodiffusion.onnx --steps 5 --smoothing one-euro --json "$OUT/diffusion_online_5_one_euro.json"
  on --model public/models/bodiffusion.onnx --steps 5 --samples 4 --smoothing one-euro --json "$OUT/diffusion_online_5_mean4_one_euro.json"
  on --model public/models/regression.onnx --smoothing one-euro --reach --json "$OUT/regression_online_one_euro_reach.json"
  on --model public/models/bodiffusion.onnx --steps 5 --smoothing one-euro --reach --json "$OUT/diffusion_online_5_one_euro_reach.json"
  on --model public/models/bodiffusion.onnx --steps 5 --samples 4 --smoothing one-euro --reach --json "$OUT/diffusion_online_5_mean4_one_euro_reach.json"
  off --model public/models/bodiffusion.onnx --steps 10 --samples 8 --json "$OUT/diffusion_offline_10_mean8.json"
) &
wait
.venv/bin/bodiffusion card --evals "$OUT" --card public/models/MODEL_CARD.md
