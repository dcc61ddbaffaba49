#!/usr/bin/env bash
# What a GPU device call sends is this checkout's tracked files and its untracked, unignored ones, at
# most 64 MiB in all — and the tracked tree is about 125 MB (the shipped models and checkpoints). For
# the length of a call, `enter` takes the weights out of the index (staged, never off the disk) and
# ignores them locally, so that only the code, the packed cache (gpu/cache: scripts/gpu_data.py) and
# the starting checkpoints in float16 (gpu/checkpoints) travel, named in the call's `carry`; `leave`
# puts everything back as it was. `size` says what would travel now.
#   scripts/gpu_tree.sh pack | enter | size | leave
# While entered, `git status` shows the weights as deleted: run `leave` straight after the call, and
# never commit in between.
set -euo pipefail
cd "$(dirname "$0")/.."
HEAVY=(checkpoints public/models tests/fixtures)
MARK="# gpu_tree.sh: out of the index for a device call"
EXCLUDE=.git/info/exclude
# The checkpoints the training schedule continues (scripts/train_gpu_schedule.sh), as they travel.
STARTS=(web-edm-foot web-edm-foot-final web-regression-foot)

travelling() {  # bytes of what a call would send (tracked, untracked-unignored, gpu/ carried)
  { git ls-files -z; git ls-files -z --others --exclude-standard; find gpu -type f -print0 2>/dev/null; } |
    xargs -0 du -cb 2>/dev/null | tail -1 | cut -f1
}

case "${1:-}" in
  pack)
    [ -f gpu/cache/train.quat.xz ] || .venv/bin/python scripts/gpu_data.py pack
    mkdir -p gpu/checkpoints
    for run in "${STARTS[@]}"; do
      .venv/bin/bodiffusion slim --float16 --checkpoint "checkpoints/$run/checkpoint.safetensors" \
        --out "gpu/checkpoints/$run.safetensors"
    done ;;
  enter)
    grep -qF "$MARK" "$EXCLUDE" 2>/dev/null && { echo "already entered: run leave first" >&2; exit 1; }
    { echo "$MARK"; printf '/%s/\n' "${HEAVY[@]}"; echo "$MARK end"; } >> "$EXCLUDE"
    git rm -r -q --cached "${HEAVY[@]}"
    echo "entered: $(( $(travelling) / 1048576 )) MiB would travel (limit 64)" ;;
  size)
    echo "$(( $(travelling) / 1048576 )) MiB would travel (limit 64)" ;;
  leave)
    git reset -q -- "${HEAVY[@]}"
    sed -i "/^$MARK\$/,/^$MARK end\$/d" "$EXCLUDE"
    git status --short | head ;;
  *) echo "usage: scripts/gpu_tree.sh pack | enter | size | leave" >&2; exit 2 ;;
esac
