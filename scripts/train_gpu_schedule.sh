#!/usr/bin/env bash
# One GPU call's worth of the open issues' training, prepared so that it needs nothing else:
#   scripts/train_gpu_schedule.sh OUT MINUTES [RUN …]
# runs every run of the schedule below (or the named ones) side by side on the one GPU, each its own
# process for MINUTES of wall time (scripts/train_gpu.sh: batch $BATCH, default 1024), under OUT/<run>/;
# the CPU cores are shared out for the windows. A run that continues a shipped model starts from a
# copy of its checkpoint (unless OUT/<run> has one already: it resumes); the others from their
# config's `init`. Levers are judged against their twin at equal wall-clock, never by the loss:
# export each (`bodiffusion export --checkpoint OUT/<run>/checkpoint.safetensors --out …`) and run
# `bodiffusion evaluate --shown` and `--proportions` on the validation split.
# On the device (whose call sends at most 64 MiB: scripts/gpu_tree.sh), the cache comes packed in
# gpu/cache and the starting checkpoints in float16 in gpu/checkpoints; with $RETURN (the call's $OUT)
# each run's EMA weights come back as $RETURN/<run>.safetensors in float16 (8 MB: 16 MiB a file, at
# most 8 files) beside logs.tar.gz (each run's train.log and log.jsonl):
#   scripts/gpu_tree.sh pack; scripts/gpu_tree.sh enter
#   device run, carry [gpu]: RETURN=$OUT scripts/train_gpu_schedule.sh /tmp/runs 7
#   scripts/gpu_tree.sh leave
# Rehearse on the CPU: PYTHON=.venv/bin/python BATCH=16 RETURN=/tmp/back scripts/train_gpu_schedule.sh /tmp/s 1 edm-more regression-more
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: scripts/train_gpu_schedule.sh OUT MINUTES [RUN …]}
MINUTES=${2:?usage: scripts/train_gpu_schedule.sh OUT MINUTES [RUN …]}
shift 2
PYTHON=${PYTHON:-python3}
MOCAP=${MOCAP:-../shared/mocap}
CACHE=${CACHE:-cache/data}
# run | config | the checkpoint it continues ('-': the config's own start) | what it serves
SCHEDULE="
edm-more               configs/web-edm-foot.json             checkpoints/web-edm-foot/checkpoint.safetensors        the levers' control: the shipped recipe (foot loss), longer (issue 24: longer training; 23: the free feet's skating)
edm-weight-decay       configs/web-edm-weight-decay.json     checkpoints/web-edm-foot/checkpoint.safetensors        issue 24: weight decay 1.0 (AdamW, lr x wd a step: what a CPU session's 2 700 steps cannot show)
edm-dropout            configs/web-edm-dropout.json          checkpoints/web-edm-foot/checkpoint.safetensors        issue 24: dropout 0.1 once the model is no longer under-fitted (at 2 600 CPU steps it was)
regression-more        configs/web-regression-foot.json      checkpoints/web-regression-foot/checkpoint.safetensors the fair regression given the same extra time (issue 24's fair comparison)
edm-deep               configs/web-edm-deep.json             -                                                      issue 24, capacity: the shipped recipe at 5 blocks, deepened from checkpoints/web-edm-foot (its 3, 2 more as the identity), at equal time against edm-more
regression-deep        configs/web-regression-deep.json      -                                                      issue 24, capacity: the fair regression alike (5 blocks from checkpoints/web-regression-foot), against regression-more
edm-final              configs/web-edm-foot-final.json       checkpoints/web-edm-foot-final/checkpoint.safetensors  the candidate to ship if edm-more beats the shipped model on validation: its final fit (train + val), as long
"
export PYTHONPATH=$PWD/export${PYTHONPATH:+:$PYTHONPATH}
if [ ! -f "$CACHE/train.npz" ] && [ -d gpu/cache ]; then
  "$PYTHON" scripts/gpu_data.py unpack --packed gpu/cache --cache "$CACHE"
elif [ ! -f "$CACHE/train.npz" ]; then
  "$PYTHON" -m bodiffusion data build --mocap "$MOCAP" --out "$CACHE" --workers "$(nproc)"
fi
for packed in gpu/checkpoints/*.safetensors; do  # the starting checkpoints where the tree came without them
  [ -f "$packed" ] || continue
  home=checkpoints/$(basename "$packed" .safetensors)
  [ -f "$home/checkpoint.safetensors" ] || { mkdir -p "$home"; cp "$packed" "$home/checkpoint.safetensors"; }
done
runs=()
while read -r name config start _; do
  [ -n "$name" ] || continue
  if [ $# -gt 0 ] && [[ ! " $* " =~ " $name " ]]; then continue; fi
  [ -f "$config" ] || { echo "schedule: $config is missing" >&2; exit 1; }
  mkdir -p "$OUT/$name"
  if [ "$start" != - ] && [ ! -f "$OUT/$name/checkpoint.safetensors" ]; then
    cp "$start" "$OUT/$name/checkpoint.safetensors"
  fi
  runs+=("$name $config")
done <<< "$SCHEDULE"
[ ${#runs[@]} -gt 0 ] || { echo "schedule: no run named $*" >&2; exit 1; }
threads=$(( $(nproc) / ${#runs[@]} ))
[ "$threads" -ge 1 ] || threads=1
pids=()
for run in "${runs[@]}"; do
  read -r name config <<< "$run"
  THREADS=$threads scripts/train_gpu.sh "$OUT/$name" "$MINUTES" "$config" > "$OUT/$name/train.log" 2>&1 &
  pids+=($!)
  echo "started $name ($config, $threads threads): $OUT/$name/train.log"
done
failed=0
for i in "${!pids[@]}"; do
  wait "${pids[$i]}" || { echo "${runs[$i]%% *} failed: see its train.log" >&2; failed=1; }
done
if [ -n "${RETURN:-}" ]; then
  mkdir -p "$RETURN"
  names=()
  for run in "${runs[@]}"; do
    name=${run%% *}
    names+=("$name/train.log" "$name/log.jsonl")
    [ -f "$OUT/$name/checkpoint.safetensors" ] &&
      "$PYTHON" -m bodiffusion slim --float16 --checkpoint "$OUT/$name/checkpoint.safetensors" --out "$RETURN/$name.safetensors"
  done
  tar -czf "$RETURN/logs.tar.gz" -C "$OUT" --ignore-failed-read "${names[@]}"
fi
exit $failed
