#!/usr/bin/env bash
# Speech-driven re-dubbing on GRID, the figures of the speech-driven issue:
#   bench/redub_eval.sh BUILD MODEL GRID_DIR LANDMARK_DIR WORK [synth options...]
# MODEL: a model built on GRID_DIR/splits/train.txt (hierface build); its
# /synth is retrained on the training split with the options given, then
#  1. hierface eval: trajectory scores of every method and baseline on the
#     test split (WORK/eval/index.html, summary.json);
#  2. every test sentence's speech re-dubbed onto its own clip, judged
#     against the clip (r0, LMD, |lag|);
#  3. cross re-dub: sentence i's speech onto sentence i+1's clip, judged
#     against sentence i's real mouth (should follow) and against sentence
#     i+1's (should not show through).
set -euo pipefail
build=$(realpath "$1") model=$(realpath "$2") grid=$(realpath "$3") lm=$(realpath "$4") work=$(realpath -m "$5")
shift 5
hf=$build/tools/hierface
export GST_PLUGIN_PATH=$build/plugins
mkdir -p "$work/redub" "$work/cross"
# SKIP_EVAL=1: keep the model's /synth and only re-dub and judge.
[ "${SKIP_EVAL:-0}" = 1 ] || "$hf" eval --corpus "$grid/video" --train "$grid/splits/train.txt" \
  --test "$grid/splits/test.txt" --model "$model" --landmarks "$lm" --report "$work/eval" "$@"

ids=$(grep -v '^#' "$grid/splits/test.txt" | sed '/^$/d')
: >"$work/redub/jobs.txt"; : >"$work/redub/pairs.txt"
: >"$work/cross/jobs.txt"; : >"$work/cross/vs-speech.txt"; : >"$work/cross/vs-footage.txt"
first=$(echo "$ids" | head -n 1) prev=
for id in $ids; do
  echo "$grid/video/$id.mpg $grid/video/$id.mpg $work/redub/$id.mp4" >>"$work/redub/jobs.txt"
  echo "$grid/video/$id.mpg $work/redub/$id.mp4" >>"$work/redub/pairs.txt"
  if [ -n "$prev" ]; then
    echo "$grid/video/$prev.mpg $grid/video/$id.mpg $work/cross/$prev-on-$id.mp4" >>"$work/cross/jobs.txt"
    echo "$grid/video/$prev.mpg $work/cross/$prev-on-$id.mp4" >>"$work/cross/vs-speech.txt"
    echo "$grid/video/$id.mpg $work/cross/$prev-on-$id.mp4" >>"$work/cross/vs-footage.txt"
  fi
  prev=$id
done
start=$(date +%s.%N)
"$hf" redub --model "$model" --pairs "$work/redub/jobs.txt"
"$hf" redub --model "$model" --pairs "$work/cross/jobs.txt"
echo "re-dubs: $(echo "$(date +%s.%N) - $start" | bc) s for $(($(wc -l <"$work/redub/jobs.txt") + $(wc -l <"$work/cross/jobs.txt"))) clips"
"$hf" judge --pairs "$work/redub/pairs.txt" -o "$work/redub/judge.jsonl"
"$hf" judge --pairs "$work/cross/vs-speech.txt" -o "$work/cross/judge-vs-speech.jsonl"
"$hf" judge --pairs "$work/cross/vs-footage.txt" -o "$work/cross/judge-vs-footage.jsonl"
/usr/bin/python3 - "$work" <<'PY'
import json, sys, statistics as st
w = sys.argv[1]
for name in ["redub/judge.jsonl", "cross/judge-vs-speech.jsonl", "cross/judge-vs-footage.jsonl"]:
    rows = [json.loads(l) for l in open(f"{w}/{name}") if l.strip()]
    r0 = [r["r0"] for r in rows if r["r0"] is not None]
    print(f"{name}: {len(rows)} pairs  r0 {st.mean(r0):.3f} (min {min(r0):.3f})  LMD {st.mean(r['lmd'] for r in rows):.4f}"
          f"  |lag| {st.mean(abs(r['lag']) for r in rows):.2f}")
PY
