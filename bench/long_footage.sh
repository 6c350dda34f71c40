#!/bin/sh
# Long footage of the GRID speaker (issue 21) and what the tracker and the
# re-dub make of it.
#
#   bench/long_footage.sh make BUILD_DIR GRID_DIR OUT_DIR [SECONDS]
#   bench/long_footage.sh measure BUILD_DIR OUT_DIR [VIDEO...]
#   bench/long_footage.sh redub BUILD_DIR OUT_DIR MODEL VIDEO [REDUB OPTIONS...]
#
# make writes, for the clips of GRID_DIR/splits/test.txt one after the other
# (SECONDS long, default 60; 30 fps, H.264 quantiser 18 + AAC 128 kbit/s):
#   plain720.mp4   1280×720, each 360×288 clip upscaled to 900×720 and padded
#   plain1080.mp4  1920×1080 (1350×1080 padded)
#   events720.mp4  as plain720 with, at
#                  9-13 s   a head turn out to 60° and back (a 2D warp:
#                           foreshortened, the nose pushed against the outline)
#                  20-23 s  a cut to other footage (a training clip, mirrored,
#                           framed closer), 23-24 s colour bars
#                  30-32 s  black, 32-34 s blurred (no face)
#                  40 s-    a second, smaller face in the top right corner
#   events1080.mp4 the same at 1920×1080
# Each clip's audio is padded to its video's length before joining (GRID's
# audio is about 20 ms short, which would drift 0.4 s a minute). There is no
# ffmpeg CLI on the platform: bench/make_long_footage.cpp (OpenCV) draws the
# frames and pipes them raw into gst-launch's x264enc, so memory stays small
# at 1080p; its WAV is muxed in afterwards. Existing outputs are kept.
#
# measure runs bench_face_count on each VIDEO (default: every .mp4 of
# OUT_DIR): frames the tracker (as hierface track/redub run it) reports
# without a face against frames where dlib's detector finds one on the whole
# decoded frame. STRIDE=N checks every N-th frame only (default 1).
#
# redub re-dubs VIDEO with its own speech (its audio track, copied to an
# audio-only file first: with the 1080p video itself as --audio the job's
# pipeline went idle and the stall watchdog ended it) by MODEL, pinned to two
# cores, tracking included (a fresh landmark cache under OUT_DIR), and prints
# the command's line and its wall time.
set -eu
usage() { sed -n '2,35p' "$0" >&2; exit 2; }
[ $# -ge 3 ] || usage
mode=$1 build=$2
shift 2
case $mode in
make)
    [ $# -ge 2 ] || usage
    grid=$1 out=$2 seconds=${3:-60}
    [ -f "$grid/splits/test.txt" ] || { echo "long_footage: $grid/splits/test.txt not found." >&2; exit 1; }
    mkdir -p "$out"
    for spec in plain:1280x720:720 plain:1920x1080:1080 events:1280x720:720 events:1920x1080:1080; do
        variant=${spec%%:*} size=${spec#*:} size=${size%:*} tag=${spec##*:}
        w=${size%x*} h=${size#*x}
        clip=$out/$variant$tag.mp4
        [ -s "$clip" ] && continue
        "$build/bench/make_long_footage" "$grid" "$size" "$variant" "$seconds" "$clip.wav" |
            gst-launch-1.0 -q -e fdsrc fd=0 ! rawvideoparse width="$w" height="$h" format=bgr framerate=30/1 \
                ! videoconvert ! x264enc quantizer=18 pass=quant speed-preset=veryfast ! video/x-h264,profile=high \
                ! mp4mux ! filesink location="$clip.video"
        gst-launch-1.0 -q -e filesrc location="$clip.video" ! qtdemux ! h264parse ! mp4mux name=m \
            ! filesink location="$clip.part" filesrc location="$clip.wav" ! wavparse ! audioconvert \
            ! avenc_aac bitrate=128000 ! aacparse ! m.
        mv "$clip.part" "$clip"
        rm -f "$clip.video" "$clip.wav"
        echo "long_footage: $clip"
    done
    ;;
measure)
    out=$1
    shift
    [ $# -gt 0 ] || set -- "$out"/*.mp4
    for v in "$@"; do "$build/bench/bench_face_count" "$v" "${STRIDE:-1}"; done
    ;;
redub)
    [ $# -ge 3 ] || usage
    out=$1 model=$2 video=$3
    shift 3
    name=$(basename "$video" .mp4)
    gst-launch-1.0 -q filesrc location="$video" ! qtdemux ! aacparse ! mp4mux ! filesink location="$out/$name.speech.m4a"
    rm -rf "$out/cache.$name"
    start=$(date +%s.%N)
    XDG_CACHE_HOME=$out/cache.$name taskset -c 0,1 "$build/tools/hierface" redub --model "$model" \
        --audio "$out/$name.speech.m4a" --background "$video" -o "$out/$name.redub.mp4" "$@"
    end=$(date +%s.%N)
    echo "long_footage: $name re-dubbed in $(echo "$end - $start" | bc) s wall (tracking included unless cached)"
    ;;
*) usage ;;
esac
