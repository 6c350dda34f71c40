#!/bin/sh
# An expression video (blinks, winks, brow raises, a squint) from a speaker
# model and a keyframe file, through the hierface plugin:
# keyframesrc (50 Hz parameters) → hierrecon (RGBA face at 25 fps, alpha =
# face mask) → videoconvert → x264 → MP4.
#
# usage: pipelines/expressions.sh MODEL [KEYFRAMES] [OUT.mp4]
#   KEYFRAMES defaults to data/keyframes/expressions.json (beside this
#   script), OUT to expressions.mp4.
# Extra hierrecon properties can be given in HIERRECON_PROPS, e.g.
#   HIERRECON_PROPS="unsharp=true width=360" pipelines/expressions.sh m.hface
# Needs GST_PLUGIN_PATH to contain the built plugin (build/plugins).
set -eu
if [ $# -lt 1 ]; then
    echo "usage: $0 MODEL [KEYFRAMES] [OUT.mp4]" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
model=$1
keyframes=${2:-$here/../data/keyframes/expressions.json}
out=${3:-expressions.mp4}
for f in "$model" "$keyframes"; do
    if [ ! -r "$f" ]; then
        echo "$0: cannot read $f" >&2
        exit 1
    fi
done
# x264 (I420) needs even sizes: a 40 ms dry run reads the face size from the
# negotiated caps, and videobox adds one black row/column when it is odd
# (no scaling). The alpha channel is dropped by I420: the face is on black.
# shellcheck disable=SC2086 # HIERRECON_PROPS is a list of words
caps=$(gst-launch-1.0 -v keyframesrc model="$model" keyframes="$keyframes" duration=0.04 \
    ! hierrecon name=r model="$model" ${HIERRECON_PROPS:-} ! fakesink 2>&1 | grep -m1 'r.GstPad:src: caps' || true)
w=$(echo "$caps" | sed -n 's/.*width=(int)\([0-9]*\).*/\1/p')
h=$(echo "$caps" | sed -n 's/.*height=(int)\([0-9]*\).*/\1/p')
if [ -z "$w" ] || [ -z "$h" ]; then
    # The dry run failed: run the real pipeline anyway so its error is shown.
    w=0 h=0
fi
# shellcheck disable=SC2086
exec gst-launch-1.0 -q -e keyframesrc model="$model" keyframes="$keyframes" \
    ! hierrecon model="$model" ${HIERRECON_PROPS:-} \
    ! videobox right=-$((w % 2)) bottom=-$((h % 2)) \
    ! videoconvert ! video/x-raw,format=I420 \
    ! x264enc speed-preset=medium tune=stillimage ! video/x-h264,profile=high \
    ! mp4mux ! filesink location="$out"
