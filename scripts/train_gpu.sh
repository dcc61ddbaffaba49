#!/usr/bin/env bash
# A short training run on a GPU machine, prepared so that it needs nothing else:
#   scripts/train_gpu.sh OUT MINUTES [CONFIG]
# builds the window cache from $MOCAP where it runs if $CACHE is not there yet, trains CONFIG
# (default configs/web.json) on CUDA for MINUTES of wall time with batch $BATCH (default 1024) and
# learning rate $LR (default the config's × √(BATCH / its batch)), beyond the config's own max_steps
# and max_hours (a shipped config stops where its model did), resuming from OUT/checkpoint if
# there is one (or from the config's `init`), and writes OUT/checkpoint.safetensors, log.jsonl and
# loss.png; $THREADS: torch's CPU threads (default the config's). Uses the Python on the PATH with this checkout's package (the GPU image has torch);
# set PYTHON=.venv/bin/python here to rehearse it on the CPU.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: scripts/train_gpu.sh OUT MINUTES [CONFIG]}
MINUTES=${2:?usage: scripts/train_gpu.sh OUT MINUTES [CONFIG]}
CONFIG=${3:-configs/web.json}
PYTHON=${PYTHON:-python3}
MOCAP=${MOCAP:-../shared/mocap}
CACHE=${CACHE:-cache/data}
BATCH=${BATCH:-1024}
export PYTHONPATH=$PWD/export${PYTHONPATH:+:$PYTHONPATH} PYTHONUNBUFFERED=1
"$PYTHON" -c "import torch; print('torch', torch.__version__, 'CUDA' if torch.cuda.is_available() else 'no CUDA: CPU')"
if [ ! -f "$CACHE/train.npz" ]; then
  "$PYTHON" -m bodiffusion data build --mocap "$MOCAP" --out "$CACHE"
fi
LR=${LR:-$("$PYTHON" -c "import json, math; c = json.load(open('$CONFIG')); print(c.get('lr', 1e-4) * math.sqrt($BATCH / c.get('batch_size', 128)))")}
"$PYTHON" -m bodiffusion train --config "$CONFIG" --out "$OUT" --cache "$CACHE" --run-minutes "$MINUTES" \
  --batch-size "$BATCH" --lr "$LR" --max-hours 1000 --max-steps 100000000 ${THREADS:+--threads "$THREADS"}
