#!/usr/bin/env bash
# Every evaluation of the model card, on the validation split of ../shared/mocap, through the
# shipped ONNX models, written to public/models/eval/; then the card's tables are regenerated
# (with eval/epsilon, the paper recipe's model shipped before, and eval/recipes, the screening of
# scripts/screen_recipes.sh). Two processes at a time, one thread each.
set -euo pipefail
cd "$(dirname "$0")/.."
MOCAP=${MOCAP:-../shared/mocap}
OUT=public/models/eval
# Offline: every validation clip (OFFLINE_CLIPS=N keeps N per source, for a quicker look). Online
# mode has a window per frame: the live budget (5 steps, one sample) and the regression on every
# validation frame; the other settings on clips evenly spread over each source, only their start.
OFFLINE_CLIPS=${OFFLINE_CLIPS:-}
ONLINE_CLIPS=${ONLINE_CLIPS:-4}
ONLINE_SECONDS=${ONLINE_SECONDS:-6}
mkdir -p "$OUT"
ev() { .venv/bin/bodiffusion evaluate --mocap "$MOCAP" --split val --threads 1 "$@" > /dev/null 2>&1; }

off() { ev --mode offline ${OFFLINE_CLIPS:+--max-clips "$OFFLINE_CLIPS"} "$@"; }
on() { ev --mode online --max-clips "$ONLINE_CLIPS" --clip-seconds "$ONLINE_SECONDS" "$@"; }
onall() { ev --mode online "$@"; }  # the live path on every validation frame: the live-budget comparison
# The validation split measures only models that never trained on it. The shipped graphs are final fits (their
# sidecars say "trained_on": "train + val (final fit)"): the card's rows are of the checkpoints before them,
# exported to a folder of their own and named here (docs/model.md, *The final fit*): MODELS=that/folder.
MODELS=${MODELS:-public/models}
D=$MODELS/bodiffusion.onnx R=$MODELS/regression.onnx
for side in "${D%.onnx}.json" "${R%.onnx}.json"; do
  if grep -q '"trained_on": "train + val' "$side"; then
    echo "$side is a final fit: it trained on the validation split, which cannot measure it; set MODELS" >&2; exit 1
  fi
done
# The page's live budget for BoDiffusion (its sidecar's default steps L and samples K a window, mirror-averaged
# where it says so: MIRROR, which the page applies to whichever model it shows; LIVE passes them) beside the 5
# and 10 steps, one sample, of the paper-style rows.
read -r L K M < <(.venv/bin/python -c "import json; d = json.load(open('${D%.onnx}.json'))['diffusion']; print(d['default_steps'], d.get('default_samples', 1), int(d.get('default_mirror', False)))")
MIRROR=$([ "$M" = 1 ] && echo --mirror || true)
LIVE="--steps $L --samples $K $MIRROR"
# OTHERS=0 skips the rows that BoDiffusion is not in (the regression's, the standing body's, the paper-recipe
# ε-model's own), where only BoDiffusion changed.
OTHERS=${OTHERS:-1}
base() { [ "$OTHERS" = 1 ] || return 0; "$@"; }
# Does a diffusion graph read x_t (denoising/), and do its samples' spread rank the shown body's error (spread/)?
dn() { .venv/bin/bodiffusion denoising --threads 1 --model "$1" --json "$OUT/denoising/$(basename "${1%.onnx}").json" > /dev/null 2>&1; }
# The shown body at the page's live budget (LIVE, below), the spread model's samples at the steps given.
sp() { .venv/bin/bodiffusion spread --threads 1 --model "$1" --shown-steps "$L" --shown-samples "$K" ${MIRROR:+--shown-mirror} --spread-model "$2" --steps "$3" --json "$OUT/spread/$4.json" > /dev/null 2>&1; }
# FIXED=0 also skips the rows that read neither shipped model (the standing body's, the paper-recipe ε-model's
# own), where both changed but not those.
FIXED=${FIXED:-1}
fixed() { [ "$FIXED" = 1 ] || return 0; base "$@"; }
mkdir -p "$OUT/denoising" "$OUT/spread" "$OUT/shown" "$OUT/proportions"
# Every row goes into one queue that two processes work through, the longest (whole split, as shown) first.
rows=()
row() { rows+=("$*"); }
# As the page shows the body (the weights it loads on WASM or WebGPU, 1€, the arms' IK, the foot stage), the
# feet locked, and from the same run the feet free (the body before the stage) and the stage on the ground
# truth's own labels (what a perfect contact estimate would give it). On WebGPU the page runs the float32 graph:
# its own body (int8's activations are quantised).
row onall --model $D $LIVE --shown --json "$OUT/shown/bodiffusion_feet_locked.json" \
  --json-free "$OUT/shown/bodiffusion_feet_free.json" --json-true-contact "$OUT/shown/bodiffusion_feet_true_contact.json"
row onall --model $D $LIVE --shown --backend webgpu --json "$OUT/shown/bodiffusion_webgpu_feet_locked.json" \
  --json-free "$OUT/shown/bodiffusion_webgpu_feet_free.json"
row onall --model $D --steps 5 --samples "$K" --shown --json "$OUT/shown/bodiffusion_5_steps_feet_locked.json"
row base onall --model $R $MIRROR --shown --json "$OUT/shown/regression_feet_locked.json" \
  --json-free "$OUT/shown/regression_feet_free.json"
# The paper-recipe ε-model (checkpoints/web-epsilon, no longer shipped) as if it were the shown model: issue 25's third row.
row fixed onall --model checkpoints/web-epsilon/spread.int8.onnx --steps 5 --shown --json "$OUT/shown/spread_feet_locked.json"
# The live path on every validation frame: the live-budget comparison.
row onall --model $D $LIVE --json "$OUT/diffusion_online_all_$L.json"
row base onall --model $R --json "$OUT/regression_online_all.json"
row fixed onall --model standing --json "$OUT/standing_online_all.json"
# The offline rows; as the page shows it: the head and wrists put at their tracking (--reach).
row off --model $D $LIVE --json "$OUT/diffusion_offline_$L.json"
for s in 5 10; do row off --model $D --steps "$s" --samples 1 --json "$OUT/diffusion_offline_$s.json"; done
row off --model $D --steps 5 --samples 4 --json "$OUT/diffusion_offline_5_mean4.json"
row off --model $D --steps 5 --reach --json "$OUT/diffusion_offline_5_reach.json"
row base off --model $R --json "$OUT/regression_offline.json"
row base off --model $R --reach --json "$OUT/regression_offline_reach.json"
row fixed off --model standing --json "$OUT/standing_offline.json"
# The spread of the shown model's own samples (the spread view draws its int8 graph's at 5 steps on WASM, float32 on
# WebGPU), and the ε-model's samples around the shown body (what the view drew before).
row sp ${D%.onnx}.int8.onnx $D 5 bodiffusion-float32
row sp ${D%.onnx}.int8.onnx ${D%.onnx}.int8.onnx 5 bodiffusion-int8
row sp ${D%.onnx}.int8.onnx ${D%.onnx}.int8.onnx "$L" bodiffusion-int8-$L-steps
row sp ${D%.onnx}.int8.onnx checkpoints/web-epsilon/spread.int8.onnx 5 epsilon-paper
row fixed sp checkpoints/web-epsilon/spread.int8.onnx checkpoints/web-epsilon/spread.int8.onnx 5 epsilon-own
# Bodies of other proportions (offline, 8 clips per source).
row off --model $D $LIVE --max-clips 8 --proportions --json "$OUT/proportions/bodiffusion.json"
row base off --model $R --max-clips 8 --proportions --json "$OUT/proportions/regression.json"
row dn $D
row dn ${D%.onnx}.int8.onnx
row fixed dn checkpoints/web-epsilon/spread.int8.onnx
# The online subset's rows (the page's variants: the 1€ filter, then IK to the tracking).
row on --model $D $LIVE --json "$OUT/diffusion_online_$L.json"
for s in 5 10; do row on --model $D --steps "$s" --samples 1 --json "$OUT/diffusion_online_$s.json"; done
row on --model $D --steps 5 --smoothing one-euro --json "$OUT/diffusion_online_5_one_euro.json"
row on --model $D --steps 5 --smoothing one-euro --reach --json "$OUT/diffusion_online_5_one_euro_reach.json"
row base on --model $R --json "$OUT/regression_online.json"
row base on --model $R --smoothing one-euro --json "$OUT/regression_online_one_euro.json"
row base on --model $R --smoothing one-euro --reach --json "$OUT/regression_online_one_euro_reach.json"
row fixed on --model standing --json "$OUT/standing_online.json"
failed=0
for r in "${rows[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n || failed=1; done
  (eval "$r" || { echo "failed: $r" >&2; exit 1; }) &
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || failed=1; done
[ "$failed" = 0 ] || { echo "some rows failed: the card is not regenerated" >&2; exit 1; }
.venv/bin/bodiffusion card --evals "$OUT" --card public/models/MODEL_CARD.md
