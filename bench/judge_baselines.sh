#!/bin/sh
# The lip-sync judge's two reference baselines on the GRID s1 test split:
#   reencode: each test clip against its own x264 re-encode (crf 23, preset
#             medium: x264's defaults), the best a re-dub can hope for;
#   other:    test clip i against test clip i+1 (a different sentence, real
#             mouth), what a mouth that ignores the audio scores.
# Prints mean r0, mean r_lag, mean LMD and the wall time per pair of each.
#
#   bench/judge_baselines.sh [BUILD_DIR] [GRID_DIR] [WORK_DIR]
#
# BUILD_DIR holds tools/hierface (default: ./build); GRID_DIR defaults to
# ../shared/data/grid/s1 beside the source tree; WORK_DIR (re-encodes,
# pair lists, JSON lines) defaults to a fresh temporary folder. Nothing is
# written into GRID_DIR. For one-core figures: taskset -c 0 bench/judge_baselines.sh ...
set -eu

here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
grid=${2:-$here/../shared/data/grid/s1}
work=${3:-$(mktemp -d "${TMPDIR:-/tmp}/judge-baselines.XXXXXX")}
tool=$build/tools/hierface
[ -x "$tool" ] || { echo "judge_baselines: $tool is not built." >&2; exit 1; }
[ -f "$grid/splits/test.txt" ] || { echo "judge_baselines: $grid/splits/test.txt not found." >&2; exit 1; }

ids=$(grep -v '^[[:space:]]*\(#\|$\)' "$grid/splits/test.txt")

. "$here/bench/baseline_pairs.sh"
baseline_pairs "$grid" "$work" "$ids" "$work/reencode.txt" "$work/other.txt"

summarise() {
    python3 - "$1" "$2" "$3" "$4" <<'PY'
import json, sys
name, path = sys.argv[1], sys.argv[2]
seconds = float(sys.argv[4]) - float(sys.argv[3])
rows = [json.loads(l) for l in open(path) if l.strip()]
def mean(k):
    v = [r[k] for r in rows if r[k] is not None]
    return sum(v) / len(v) if v else float("nan")
lags = sorted(r["lag"] for r in rows if r["lag"] is not None)
print(f"{name:9s} pairs {len(rows):3d}  r0 {mean('r0'):.3f}  r_lag {mean('r_lag'):.3f}  "
      f"lmd {mean('lmd'):.4f}  lag median {lags[len(lags)//2] if lags else 'n/a'}  "
      f"{seconds / max(1, len(rows)):.2f} s/pair")
PY
}

for b in reencode other; do
    start=$(date +%s.%N)
    "$tool" judge --pairs "$work/$b.txt" -o "$work/$b.jsonl"
    end=$(date +%s.%N)
    summarise "$b" "$work/$b.jsonl" "$start" "$end"
done
echo "JSON lines in $work"
