# Sourced by the judge benchmarks: the two baselines of the lip-sync judge
# on a GRID split.
#   baseline_pairs GRID_DIR WORK_DIR IDS REENCODE_LIST OTHER_LIST
# writes "TRUTH SYNTH" lines: each clip vs its x264 re-encode at quantiser
# 23 (made once into WORK_DIR/reencode), and each clip vs the next
# sentence's clip (the last wraps to the first). IDS: newline-separated.
baseline_pairs() {
    _grid=$1 _work=$2 _ids=$3 _reencode=$4 _other=$5
    mkdir -p "$_work/reencode"
    _first=$(echo "$_ids" | head -n 1)
    : >"$_reencode"
    : >"$_other"
    _prev=
    for _id in $_ids; do
        _out=$_work/reencode/$_id.mp4
        if [ ! -s "$_out" ]; then
            # ignore-scr: the re-encode holds the same contiguous frames the
            # media reader decodes (docs/platform.md, GRID timestamps).
            gst-launch-1.0 -q filesrc location="$_grid/video/$_id.mpg" ! mpegpsdemux ignore-scr=true ! mpegvideoparse ! \
                avdec_mpeg2video ! videoconvert ! x264enc pass=qual quantizer=23 speed-preset=medium ! mp4mux ! \
                filesink location="$_out.tmp" >/dev/null
            mv "$_out.tmp" "$_out"
        fi
        echo "$_grid/video/$_id.mpg $_out" >>"$_reencode"
        [ -n "$_prev" ] && echo "$_grid/video/$_prev.mpg $_grid/video/$_id.mpg" >>"$_other"
        _prev=$_id
    done
    echo "$_grid/video/$_prev.mpg $_grid/video/$_first.mpg" >>"$_other"
}
