#!/usr/bin/env bash
# How long one short re-dub takes once the model is loaded (the speech-driven
# issue's target: a 3 s re-dub <= 3 s wall on one core):
#   bench/redub_speed.sh BUILD MODEL CLIP [CLIP ...]
# Each CLIP's own sound is re-dubbed onto it (GRID clips are 3 s), on one core
# (taskset -c ${CORE:-0}), all jobs through one `hierface redub --pairs` so the
# model is loaded once. Two passes in an empty landmark cache:
#   1. footage never seen: every background is tracked by dlib in the job;
#   2. the same footage again: its landmarks come from the cache (as after
#      `hierface track`).
# Prints per job: wall and process CPU seconds (CPU time does not include
# waiting for a core, so it is the figure to read on a shared machine), and the
# model load (the pass's wall time minus its jobs). Use a release build.
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: bench/redub_speed.sh BUILD MODEL CLIP [CLIP ...]" >&2; exit 2; }
build=$(realpath "$1") model=$(realpath "$2")
shift 2
hf=$build/tools/hierface
[ -x "$hf" ] || { echo "redub_speed.sh: $hf is missing (meson compile -C $build)" >&2; exit 1; }
export GST_PLUGIN_PATH=$build/plugins
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export XDG_CACHE_HOME=$work/cache
: >"$work/pairs.txt"
n=0
for clip in "$@"; do
  clip=$(realpath "$clip")
  echo "$clip $clip $work/out-$n.mp4" >>"$work/pairs.txt"
  n=$((n + 1))
done
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); core ${CORE:-0}; $n clips"
for pass in "footage tracked in the job" "footage landmarks cached"; do
  start=$(date +%s.%N)
  taskset -c "${CORE:-0}" "$hf" redub --model "$model" --pairs "$work/pairs.txt" >"$work/log.txt"
  total=$(echo "$(date +%s.%N) - $start" | bc)
  /usr/bin/python3 - "$work/log.txt" "$total" "$pass" <<'PY'
import re, statistics, sys
log, total, name = sys.argv[1], float(sys.argv[2]), sys.argv[3]
jobs = [tuple(map(float, m.groups())) for m in
        (re.search(r"speech ([0-9.]+) s;.* in ([0-9.]+) s \(CPU ([0-9.]+) s\)", l) for l in open(log)) if m]
if not jobs:
    sys.exit("redub_speed.sh: no job lines in the redub output")
speech = statistics.median(j[0] for j in jobs)
wall = statistics.median(j[1] for j in jobs)
cpu = statistics.median(j[2] for j in jobs)
print(f"{name}: {len(jobs)} jobs of {speech:.2f} s speech: median wall {wall:.2f} s, CPU {cpu:.2f} s per job"
      f" ({speech / cpu:.1f}x real time on CPU); model load + start {total - sum(j[1] for j in jobs):.2f} s")
PY
done
