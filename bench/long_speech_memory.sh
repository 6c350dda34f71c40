#!/usr/bin/env bash
# Peak memory of decoding long speech (issue 11: "10 minutes of speech: flat
# memory, measured"): one minute of speech, and the same minute ten times
# over (10 min), through `filesrc ! decodebin ! mfcc ! hmcmsynth ! fakesink`
# — the element decodes segments cut at pauses (at most --max-segment
# frames, segmentAtSilences) and sends each on, so its peak RSS should not
# grow with the input. Prints the peak RSS (GNU time) and wall time of each.
#
#   bench/long_speech_memory.sh MODEL CLIP... [-- BUILD_DIR]
# MODEL: a model with /speech and /synth (e.g. GRID s1 model 2); CLIPs:
# clips or audio files whose sound makes the minute (the first 60 s of
# them, concatenated). BUILD_DIR (default build-rel, else build) holds the
# plugin. Work files go to ${WORK:-/tmp/hf-long-speech}.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,14p' "$0"; exit 2; }
model=$1; shift
clips=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do clips+=("$1"); shift; done
[ "${1:-}" = -- ] && shift
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build-rel}
[ -d "$build/plugins" ] || build=$here/build
export GST_PLUGIN_PATH="$build/plugins${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
work=${WORK:-/tmp/hf-long-speech}
mkdir -p "$work"

# One minute of 16 kHz mono S16 speech from the clips, then 10 x 1 min.
: > "$work/all.raw"
for clip in "${clips[@]}"; do
  gst-launch-1.0 -q filesrc location="$clip" ! decodebin ! audioconvert ! audioresample \
    ! audio/x-raw,format=S16LE,rate=16000,channels=1 ! filesink location="$work/clip.raw"
  cat "$work/clip.raw" >> "$work/all.raw"
  [ "$(stat -c %s "$work/all.raw")" -ge $((60 * 16000 * 2)) ] && break
done
/usr/bin/python3 - "$work" <<'PY'
import sys, wave
import numpy as np
work = sys.argv[1]
x = np.fromfile(work + '/all.raw', dtype='<i2')
if x.size < 60 * 16000:
    sys.exit('long_speech_memory: the clips hold only %.1f s of sound; give more clips' % (x.size / 16000))
minute = x[:60 * 16000]
for name, y in (('1min', minute), ('10min', np.tile(minute, 10))):
    with wave.open('%s/speech-%s.wav' % (work, name), 'wb') as w:
        w.setnchannels(1); w.setsampwidth(2); w.setframerate(16000); w.writeframes(y.tobytes())
PY

echo "model $model, plugin from $build"
printf '%-8s %14s %10s %12s\n' speech "peak RSS MiB" "wall s" "params out"
for d in 1min 10min; do
  # -v prints fakesink's last-message per buffer: one per 20 ms frame out.
  /usr/bin/time -f '%M %e' -o "$work/time-$d.txt" gst-launch-1.0 -v filesrc location="$work/speech-$d.wav" \
    ! decodebin ! audioconvert ! audio/x-raw,channels=1 ! audioresample ! mfcc model="$model" \
    ! hmcmsynth model="$model" ! fakesink name=sink sync=false silent=false 2>/dev/null \
    | grep -c 'last-message = chain' > "$work/buffers-$d.txt" || true
  read -r kb wall < "$work/time-$d.txt"
  printf '%-8s %14.1f %10.1f %12s\n' "$d" "$(echo "$kb / 1024" | bc -l)" "$wall" "$(cat "$work/buffers-$d.txt")"
done
