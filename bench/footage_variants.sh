#!/bin/sh
# Copies of the GRID test clips at other sizes and under other light
# (issue 12), with their landmarks, for bench/footage_eval.sh:
#
#   bench/footage_variants.sh GRID_DIR LANDMARK_DIR OUT_DIR [VARIANT...]
#
# writes OUT_DIR/VARIANT/video/<id>.mp4 and OUT_DIR/VARIANT/lm/<id>.landmarks
# for every clip of GRID_DIR/splits/test.txt. Variants (default: all):
#   native   the clip re-encoded as the others are (the reference)
#   s0.75    270×216   s2  720×576   s3.75  1350×1080 (videoscale method=catrom)
#   litA     brightness +0.08, contrast ×1.15   litB  −0.08, ×0.85
#   litC     brightness +0.15                   litD  −0.15   (videobalance)
# There is no ffmpeg CLI on the platform: GStreamer decodes, scales (catrom:
# bicubic, ffmpeg's default) and re-lights (videobalance scales and shifts
# luma, as ffmpeg's eq), and re-encodes with x264 at quantiser 10 (high
# quality, so the encoder adds little). The landmarks are the stored ones
# mapped pixel centre to pixel centre (bench/footage_landmarks.py), not
# tracked again, so a variant changes only the pixels. Existing outputs are
# kept (delete a variant's folder to remake it).
set -eu
[ $# -ge 3 ] || { sed -n '2,19p' "$0" >&2; exit 2; }
grid=$1 lm=$2 out=$3
shift 3
[ -f "$grid/splits/test.txt" ] || { echo "footage_variants: $grid/splits/test.txt not found." >&2; exit 1; }
[ -d "$lm" ] || { echo "footage_variants: no landmark folder $lm." >&2; exit 1; }
here=$(cd "$(dirname "$0")" && pwd)
variants=${*:-native s0.75 s2 s3.75 litA litB litC litD}
ids=$(grep -v '^[[:space:]]*\(#\|$\)' "$grid/splits/test.txt")
# Source size: the landmark files say it (GRID: 360×288).
for v in $variants; do
    case $v in
        native) filter=identity scale=1 ;;
        s0.75) filter="videoscale method=catrom ! video/x-raw,width=270,height=216" scale=0.75 ;;
        s2) filter="videoscale method=catrom ! video/x-raw,width=720,height=576" scale=2 ;;
        s3.75) filter="videoscale method=catrom ! video/x-raw,width=1350,height=1080" scale=3.75 ;;
        litA) filter="videobalance brightness=0.08 contrast=1.15" scale=1 ;;
        litB) filter="videobalance brightness=-0.08 contrast=0.85" scale=1 ;;
        litC) filter="videobalance brightness=0.15" scale=1 ;;
        litD) filter="videobalance brightness=-0.15" scale=1 ;;
        *) echo "footage_variants: unknown variant '$v'." >&2; exit 2 ;;
    esac
    mkdir -p "$out/$v/video" "$out/$v/lm"
    for id in $ids; do
        clip=$out/$v/video/$id.mp4
        if [ ! -s "$clip" ]; then
            # shellcheck disable=SC2086 # $filter is a pipeline fragment
            gst-launch-1.0 -q -e filesrc location="$grid/video/$id.mpg" ! mpegpsdemux name=d ignore-scr=true \
                d. ! queue ! mpegvideoparse ! avdec_mpeg2video ! videoconvert ! $filter ! videoconvert \
                ! x264enc quantizer=10 pass=quant speed-preset=fast ! video/x-h264,profile=high ! mp4mux name=m \
                ! filesink location="$clip.part" \
                d. ! queue ! decodebin ! audioconvert ! audioresample ! avenc_aac ! m.
            mv "$clip.part" "$clip"
        fi
        /usr/bin/python3 "$here/footage_landmarks.py" "$lm/$id.landmarks" "$scale" "$id.mp4" "$out/$v/lm/$id.landmarks"
    done
    echo "footage_variants: $v: $(echo "$ids" | wc -l) clips in $out/$v"
done
