#!/bin/sh
# Resynthesis figures on tuning clips of the training split (issue 12): the
# rendering options and detail gains were chosen on these, never on the test
# split. The tuning clips are every 22nd id of GRID_DIR/splits/train.txt (11
# clips: bbaf2n bgwu8p … swwc7a); build the detail tables of the MODEL
# judged here with `hierface detail … --skip-clips WORK/tune.txt` so their
# frames are not stored. Prints mean r0 (and the lowest), LMD, face PSNR
# (and the worst clip's), mouth and inner-face sharpness and flicker
# (hierface judge, SYNTH over the original).
#
#   bench/resynth_tune.sh BUILD_DIR MODEL GRID_DIR LANDMARK_DIR WORK_DIR [RESYNTH OPTIONS...]
#
# e.g. bench/resynth_tune.sh build m2-tune.hface ../shared/data/grid/s1 /work/cache/grid-lm \
#          /tmp/tune-bilinear-paste --bilinear-paste
set -eu
. "$(dirname "$0")/resynth_inputs.sh"
resynth_inputs resynth_tune train.txt 2,14 "$@"
shift 5
mkdir -p "$work"
grep -v '^[[:space:]]*\(#\|$\)' "$grid/splits/train.txt" | awk 'NR % 22 == 1' >"$work/tune.txt"
: >"$work/psnr.jsonl"
: >"$work/pairs.txt"
for id in $(cat "$work/tune.txt"); do
    "$tool" resynth --model "$model" --landmarks "$lmdir" "$grid/video/$id.mpg" -o "$work/$id.mp4" \
        --psnr "$work/psnr.jsonl" "$@" >/dev/null 2>"$work/$id.log"
    echo "$grid/video/$id.mpg $work/$id.mp4" >>"$work/pairs.txt"
done
"$tool" judge --pairs "$work/pairs.txt" -o "$work/judge.jsonl" >/dev/null 2>"$work/judge.log"
python3 - "$work" "$*" <<'PY'
import json, sys
work, opts = sys.argv[1], sys.argv[2] or "(defaults)"
judged = [json.loads(l) for l in open(f"{work}/judge.jsonl") if l.strip()]
psnr = [json.loads(l)["psnr_mean"] for l in open(f"{work}/psnr.jsonl") if l.strip()]
def mean(key):
    v = [r[key] for r in judged if r.get(key) is not None]
    return sum(v) / len(v) if v else float("nan")
print(f"resynth options {opts}; {len(judged)} tuning clips")
print(f"r0 {mean('r0'):.3f} (lowest {min(r['r0'] for r in judged):.3f})  LMD {mean('lmd'):.4f}  "
      f"face PSNR {sum(psnr) / len(psnr):.2f} dB (worst {min(psnr):.2f})  sharpness mouth {mean('sharp_mouth'):.3f} "
      f"face {mean('sharp_face'):.3f}  flicker {mean('flicker'):.3f}")
PY
