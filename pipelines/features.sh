#!/bin/sh
# Speech features of a clip's audio track through the hierface plugin:
# clipsrc (the one media reader) → 16 kHz mono float → mfcc → a file of
# raw native-endian float32 frames (50 per second, `dims` values each; see
# plugins/common/include/hierface/gst/features_caps.h), or counted only.
#
# usage: pipelines/features.sh CLIP [OUT.f32] [MFCC-PROPERTY=VALUE ...]
#   e.g. pipelines/features.sh bbaf2n.mpg bbaf2n.f32 cmn=none deltas=true
# Needs GST_PLUGIN_PATH to contain the built plugin (build/plugins).
# Twin test: tests/pipelines/launch_lines.cpp (FeaturesScript, FeaturesLine).
set -eu
if [ $# -lt 1 ]; then
    echo "usage: $0 CLIP [OUT.f32] [MFCC-PROPERTY=VALUE ...]" >&2
    exit 2
fi
clip=$1
out=${2:-}
[ $# -ge 2 ] && shift 2 || shift 1
if [ -n "$out" ]; then
    sink="filesink location=$out"
else
    sink="fakesink"
fi
# shellcheck disable=SC2086,SC2068 # the mfcc properties and the sink are words
exec gst-launch-1.0 -q clipsrc location="$clip" \
    ! audioconvert ! audioresample ! audio/x-raw,rate=16000,channels=1,format=F32LE \
    ! mfcc "$@" ! $sink
