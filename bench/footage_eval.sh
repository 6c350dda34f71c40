#!/bin/sh
# Resynthesis of footage at other sizes and under other light (issue 12):
#
#   bench/footage_eval.sh BUILD_DIR MODEL FOOTAGE_DIR VARIANT OUT.jsonl [MAX_CLIPS [RESYNTH OPTIONS...]]
#
# runs `hierface resynth` on every clip of FOOTAGE_DIR/VARIANT (made by
# bench/footage_variants.sh) with that variant's landmarks, appends one JSON
# line per clip to OUT.jsonl (emptied first: face PSNR, upper-face SSIM, ...),
# and prints the variant's means and worst clip. MAX_CLIPS (default all)
# takes the first clips in name order; further arguments go to every
# resynth (e.g. --no-colour-match --no-scale-fit for the thesis's paste).
# Compare variants with bench/footage_compare.py NATIVE.jsonl VARIANT.jsonl...
set -eu
[ $# -ge 5 ] || { sed -n '2,12p' "$0" >&2; exit 2; }
build=$1 model=$2 footage=$3 variant=$4 out=$5
max=${6:-0}
[ $# -ge 6 ] && shift 6 || shift 5
tool=$build/tools/hierface
export GST_PLUGIN_PATH="$build/plugins${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
[ -x "$tool" ] || { echo "footage_eval: $tool is not built." >&2; exit 1; }
[ -f "$model" ] || { echo "footage_eval: no model $model." >&2; exit 1; }
[ -d "$footage/$variant/video" ] || { echo "footage_eval: no variant $footage/$variant (bench/footage_variants.sh)." >&2; exit 1; }
: >"$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=0
for clip in "$footage/$variant"/video/*.mp4; do
    n=$((n + 1))
    [ "$max" -gt 0 ] && [ $n -gt "$max" ] && break
    "$tool" resynth --model "$model" --landmarks "$footage/$variant/lm" "$clip" -o "$tmp/out.mp4" \
        --psnr "$out" "$@" >/dev/null 2>>"$tmp/log" || { cat "$tmp/log" >&2; exit 1; }
done
/usr/bin/python3 "$(dirname "$0")/footage_compare.py" "$out"
