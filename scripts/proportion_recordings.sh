#!/bin/sh
# The people of other proportions that tests/browser/proportions.test.ts plays through the emulated
# headset, derived from a validation clip (CMU subject 02 is held out of training): the model's own
# body, a long-armed person (arms × 1.08) and a short-legged one (legs × 0.93), each punching for 5 s
# (CMU 02_05 from 4 s) and standing in their T-pose for 1 s (to calibrate on). Each person's
# tracking is their own, in their metres; the ground truth is the motion on the model's skeleton
# after calibration by head height (export/bodiffusion/browser/recording.py).
# Usage: sh scripts/proportion_recordings.sh [mocap folder, ../shared/mocap by default]
set -eu
MOCAP=${1:-../shared/mocap}
OUT=tests/fixtures/recordings
LICENCE="CMU Graphics Lab Motion Capture Database (mocap.cs.cmu.edu; created with funding from NSF EIA-0196217), free for all uses"
for person in own: long-arms:arms=1.08 short-legs:legs=0.93; do
  name=${person%%:*}
  body=${person#*:}
  .venv/bin/bodiffusion recording --mocap "$MOCAP/cmu/02/02_05.bvh.gz" --start 4 --seconds 5 --body "$body" \
    --licence "$LICENCE" --out "$OUT/$name.json"
  .venv/bin/bodiffusion recording --t-pose --body "$body" --out "$OUT/$name-tpose.json"
done
