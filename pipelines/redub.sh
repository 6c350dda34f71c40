#!/bin/sh
# New speech onto background footage in one gst-launch-1.0 line, the
# pipeline `hierface redub` runs in-process:
#   speech: clipsrc ! mono ! tee
#     tee ! queue ! 16 kHz ! mfcc model=M (speech PCA) ! hmcmsynth ! hierrecon ! bgcompose.face
#     tee ! queue ! AAC ! mp4mux
#   background: clipsrc ! landmarktrack ! bgcompose.background
#   bgcompose region=R ! x264 ! mp4mux ! OUT
# Both tee branches have unbounded queues: mfcc (utterance CMN) and
# hmcmsynth hold the speech until its end (or a pause every max-segment
# frames) while mp4mux waits for video, so a bounded queue on the sound
# would fill and stall the tee (docs/platform.md).
#
# Differences from hierface redub: the picture lasts as long as the shorter
# input (hierface redub --fit trim) while the sound lasts as long as the
# speech; landmarks are tracked with dlib unless LANDMARKS names a file;
# the background's width and height must be even (x264, 4:2:0); the face is
# drawn at the model's size and resized by the paste's similarity (hierface
# redub draws it at the paste size: sharper on larger footage). When the
# speech is much longer than the background, the MP4's long sound-only tail
# keeps hierface's own reader (clipsrc) from finding its video stream:
# use hierface redub (--fit hold) for such inputs.
#
# usage: pipelines/redub.sh MODEL SPEECH BACKGROUND OUT.mp4
# Environment:
#   REGION     bgcompose region (default: the model's speech-driven region
#              from `hierface redub --print-region`; "face" for the whole face)
#   LANDMARKS  landmark file of the background (landmarktrack landmark-file)
#   SCALE_FIT  bgcompose scale-fit: true (default; footage of any size) or false
#   COLOUR_MATCH  bgcompose colour-match: true (default; the face takes the
#              footage's light) or false (the model's colours)
#   HIERFACE   the hierface tool (default: build/tools/hierface beside this
#              script, else hierface on PATH)
# Needs GST_PLUGIN_PATH to contain the built plugin (build/plugins).
# Twin test: tests/pipelines/redub_lines.cpp (RedubScript).
set -eu
if [ $# -ne 4 ]; then
    echo "usage: $0 MODEL SPEECH BACKGROUND OUT.mp4" >&2
    exit 2
fi
model=$1 speech=$2 background=$3 out=$4
for f in "$model" "$speech" "$background"; do
    if [ ! -r "$f" ]; then
        echo "$0: cannot read $f" >&2
        exit 1
    fi
done
here=$(cd "$(dirname "$0")" && pwd)
hierface=${HIERFACE:-$here/../build/tools/hierface}
[ -x "$hierface" ] || hierface=hierface
if [ -z "${REGION+set}" ]; then
    REGION=$("$hierface" redub --model "$model" --print-region)
fi
[ "$REGION" = face ] && REGION=
scale_fit=${SCALE_FIT:-true} colour_match=${COLOUR_MATCH:-true}
for v in "$scale_fit" "$colour_match"; do
    case $v in
        true | false) ;;
        *)
            echo "$0: SCALE_FIT and COLOUR_MATCH must be true or false, not '$v'" >&2
            exit 2
            ;;
    esac
done
track="landmarktrack"
[ -n "${LANDMARKS:-}" ] && track="landmarktrack landmark-file=$LANDMARKS"
unbounded="queue max-size-buffers=0 max-size-bytes=0 max-size-time=0"
aac=avenc_aac
gst-inspect-1.0 avenc_aac >/dev/null 2>&1 || aac=voaacenc
# shellcheck disable=SC2086 # $track, $unbounded and $aac are lists of words
exec gst-launch-1.0 -q \
    clipsrc location="$speech" name=s s.audio ! audioconvert ! audio/x-raw,channels=1 ! tee name=t \
    t. ! $unbounded ! audioresample ! mfcc model="$model" ! hmcmsynth model="$model" \
        ! hierrecon model="$model" ! c.face \
    t. ! $unbounded ! audioconvert ! audioresample ! $aac ! aacparse ! mux. \
    clipsrc location="$background" name=b b.video ! videoconvert ! $track ! c.background \
    bgcompose name=c region="$REGION" face-eos=stop scale-fit="$scale_fit" colour-match="$colour_match" ! videoconvert ! video/x-raw,format=I420 \
        ! x264enc pass=quant quantizer=18 speed-preset=faster ! h264parse ! mux. \
    mp4mux name=mux ! filesink location="$out"
