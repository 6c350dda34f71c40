#!/usr/bin/env bash
# Whole-process start-up figures, side by side with a reference doing the
# same work without hierface (issue 10, docs/architecture.md "What each
# binary links"):
#   hierface --help                                   target <= 30 ms
#   gst-launch with mfcc vs the same line with identity   target <= 2x
#   hierface features vs sphinx_fe, 60 s of 16 kHz WAV    target <= 2x
#   whether the plugin loads GDAL (OpenCV imgcodecs)      target: no
# Median wall time of >= 10 runs after warm-up runs (hyperfine when
# installed, else a date +%s%N loop), plus mean CPU time (user + system) from
# hyperfine: on a busy machine wall time includes waiting for a core, CPU
# time does not. A debugoptimized build is fine (start-up is loading, not
# our code's speed).
#
# Usage: bench/startup.sh [BUILD_DIR] [RUNS]   (defaults: build, 20)
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
runs=${2:-20}
[ "$runs" -ge 10 ] || { echo "startup.sh: use at least 10 runs" >&2; exit 2; }
tool=$build/tools/hierface
plugin=$build/plugins/libgsthierface.so
for f in "$tool" "$plugin"; do
  [ -e "$f" ] || { echo "startup.sh: $f is missing (meson compile -C $build)" >&2; exit 1; }
done
command -v sphinx_fe >/dev/null || { echo "startup.sh: sphinx_fe missing (Debian sphinxbase-utils)" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# GStreamer: our plugin first, an own registry made once here (warm for
# every measured run: the plugin file does not change between runs).
export GST_PLUGIN_PATH_1_0=$build/plugins GST_REGISTRY_1_0=$work/registry.bin
gst-inspect-1.0 mfcc >/dev/null

# 60 s of speech: the checked-in 1.5 s excerpt 40 times (tests/data/mfcc).
python3 - "$work/speech60.wav" <<'EOF'
import sys, wave
src = wave.open('tests/data/mfcc/lj001-0001_1.0-2.5s_16k.wav', 'rb')
params, frames = src.getparams(), src.readframes(src.getnframes())
with wave.open(sys.argv[1], 'wb') as out:
    out.setparams(params)
    out.writeframes(frames * 40)
EOF

# sphinx_fe set up as the same analysis as ours (tests/data/mfcc/README.md).
sphinx_opts="-samprate 16000 -frate 50 -wlen 0.020 -nfft 512 -nfilt 26 -ncep 13 -lowerf 0 -upperf 8000
  -alpha 0 -dither no -remove_dc no -remove_noise no -remove_silence no -transform dct -round_filters no
  -unit_area no -mswav yes -ofmt text"
caps="audio/x-raw,format=F32LE,rate=16000,channels=1"
launch="gst-launch-1.0 -q audiotestsrc num-buffers=50 ! audioconvert ! $caps"

# time_ms NAME COMMAND...: prints "median_ms cpu_ms" (cpu "-" without hyperfine).
time_ms() {
  local name=$1
  shift
  if command -v hyperfine >/dev/null; then
    hyperfine --shell=none --warmup 3 --runs "$runs" --style none --export-json "$work/$name.json" \
      "$*" >/dev/null 2>&1
    python3 -c 'import json, sys
r = json.load(open(sys.argv[1]))["results"][0]
print("%.1f %.1f" % (1e3 * r["median"], 1e3 * (r["user"] + r["system"])))' "$work/$name.json"
  else
    local i s e
    for i in 1 2 3; do "$@" >/dev/null 2>&1; done
    for ((i = 0; i < runs; i++)); do
      s=$(date +%s%N)
      "$@" >/dev/null 2>&1
      e=$(date +%s%N)
      echo $(((e - s) / 1000))
    done | sort -n | awk '{v[NR] = $1} END {m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.1f -\n", m / 1000}'
  fi
}

row() {  # row LABEL "MEDIAN CPU" [NOTE]
  local t=($2)
  printf '%-46s %8s ms %8s ms   %s\n' "$1" "${t[0]}" "${t[1]}" "${3:-}"
}
ratio() { python3 -c 'import sys; print("%.2fx" % (float(sys.argv[1]) / float(sys.argv[2])))' "$1" "$2"; }
compare() {  # compare LABEL "MEDIAN CPU" "MEDIAN CPU": the first over the second
  local a=($2) b=($3)
  local s="wall $(ratio "${a[0]}" "${b[0]}")"
  [ "${a[1]}" = - ] || s+=", CPU $(ratio "${a[1]}" "${b[1]}")"
  echo "  $1: $s (target <= 2x)"
}

echo "hierface start-up, $runs runs each ($(command -v hyperfine >/dev/null && echo hyperfine || echo 'date loop'))," \
  "load average $(cut -d' ' -f1-3 /proc/loadavg), build $build"
printf '%-46s %11s %11s\n' "" "median wall" "mean CPU"

help=$(time_ms help "$tool" --help)
row "hierface --help" "$help" "target <= 30 ms"

mfcc=$(time_ms mfcc $launch ! mfcc ! fakesink)
ident=$(time_ms identity $launch ! identity ! fakesink)
row "gst-launch ... ! mfcc ! fakesink" "$mfcc"
row "gst-launch ... ! identity ! fakesink" "$ident"
compare "mfcc / identity" "$mfcc" "$ident"

ours=$(time_ms features "$tool" features "$work/speech60.wav" -o "$work/features.csv")
theirs=$(time_ms sphinx_fe sphinx_fe $sphinx_opts -i "$work/speech60.wav" -o "$work/sphinx.txt")
row "hierface features, 60 s WAV" "$ours"
row "sphinx_fe, same WAV, same analysis" "$theirs"
compare "hierface / sphinx_fe" "$ours" "$theirs"

libs=$(ldd "$plugin")
echo "plugin loads $(echo "$libs" | wc -l) libraries; GDAL: $(echo "$libs" | grep -q libgdal && echo YES || echo no)," \
  "OpenCV imgcodecs: $(echo "$libs" | grep -q libopencv_imgcodecs && echo YES || echo no)," \
  "libhdf5 at start: $(echo "$libs" | grep -q libhdf5 && echo YES || echo no)"
