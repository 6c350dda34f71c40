#!/usr/bin/env bash
# Features -> appearance parameters on one core, per method (issue 11
# target: >= 100x real time), with bench_synth: on GRID s1's test sentences
# with MODEL (a GRID model with /synth, e.g. built on splits/train.txt) when
# the corpus is beside the clone, else on a synthetic speaker built here
# (10 clips, `hierface build` with a demo-sized /synth).
#
#   meson setup --buildtype=release build-rel && meson compile -C build-rel
#   bench/synth_speed.sh [MODEL] [BUILD_DIR]      (default build-rel)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
model=${1:-}
build=$(realpath -m "${2:-$here/build-rel}")
grid=${HIERFACE_DATA:-$here/../shared/data}/grid/s1
export OPENBLAS_NUM_THREADS=1
if [ -d "$grid/video" ] && [ -n "$model" ]; then
  mapfile -t clips < <(sed "s|^|$grid/video/|; s|\$|.mpg|" "$grid/splits/test.txt")
  echo "GRID s1 test sentences (${#clips[@]}), model $model"
else
  work=${WORK:-/tmp/hf-synth-speed}
  model=$work/synthetic.hface
  if [ ! -f "$model" ]; then
    "$build/tools/hierface" synthetic "$work/corpus" --clips 10 --seed 1
    "$build/tools/hierface" build "$work/corpus" --landmarks "$work/corpus/truth" -o "$model" \
      --states 40 --clusters 40 --restarts 1
  fi
  mapfile -t clips < <(ls "$work"/corpus/video/*)
  echo "synthetic speaker (GRID or MODEL not given), ${#clips[@]} clips, model $model"
fi
echo "load average $(cut -d' ' -f1-3 /proc/loadavg)"
taskset -c 0 "$build/bench/bench_synth" "$model" "${clips[@]}"
