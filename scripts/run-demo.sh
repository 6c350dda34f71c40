#!/usr/bin/env bash
# The main job on the built-in default data: installs, builds, then runs the
# stages that exist today on GRID s1 (if ../shared/data/grid/s1 is there) or
# on a freshly generated synthetic speaker. Results go to $OUT (build/demo).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

bash scripts/install-deps.sh
BUILD=$(realpath -m "${BUILD:-build}")
[ -f "$BUILD/build.ninja" ] || meson setup "$BUILD" .
meson compile -C "$BUILD"
hf="$BUILD/tools/hierface"
export GST_PLUGIN_PATH="$BUILD/plugins${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"

OUT=${OUT:-$BUILD/demo}
mkdir -p "$OUT"
grid=${HIERFACE_DATA:-$root/../shared/data}/grid/s1
if [ -d "$grid/video" ]; then
  corpus=$grid
  echo "== corpus: GRID s1 ($grid)"
else
  corpus=$OUT/synthetic
  echo "== corpus: synthetic speaker (GRID not found at $grid)"
  [ -f "$corpus/splits/test.txt" ] || "$hf" synthetic "$corpus" --clips 10 --seed 1
fi

# Demo size: a few clips keep the first run short; DEMO_CLIPS=all for every clip.
n=${DEMO_CLIPS:-20}
train_list=$OUT/train.txt test_list=$OUT/test.txt
if [ "$n" = all ]; then
  cp "$corpus/splits/train.txt" "$train_list"; cp "$corpus/splits/test.txt" "$test_list"
else
  head -n "$n" "$corpus/splits/train.txt" > "$train_list"
  head -n 3 "$corpus/splits/test.txt" > "$test_list"
fi

echo "== speech model from $(wc -l < "$train_list") training clips"
"$hf" speech "$corpus" --clips "$train_list" --standardise -o "$OUT/speaker.hface"

echo "== features of the test clips: hierface features vs gst-launch mfcc"
mkdir -p "$OUT/features"
while read -r id; do
  clip=$(ls "$corpus"/video/"$id".* | head -n 1)
  "$hf" features "$clip" -o "$OUT/features/$id.csv"
  "$hf" features "$clip" --model "$OUT/speaker.hface" -o "$OUT/features/$id.pca.csv"
  cli_frames=$(( $(wc -l < "$OUT/features/$id.csv") - 1 ))
  bash pipelines/features.sh "$clip" "$OUT/features/$id.f32" cmn=utterance
  gst_frames=$(( $(stat -c %s "$OUT/features/$id.f32") / (4 * 13) ))
  status=ok; [ "$cli_frames" = "$gst_frames" ] || status=MISMATCH
  echo "$id: hierface features $cli_frames frames, gst-launch mfcc $gst_frames frames: $status"
  [ "$status" = ok ]
done < "$test_list"

echo "== landmarks of the test clips (dlib bootstrap, then the thesis DSM tracker)"
mapfile -t test_clips < <(while read -r id; do ls "$corpus"/video/"$id".* | head -n 1; done < "$test_list")
"$hf" track "${test_clips[@]}" --method dlib --out "$OUT/landmarks"
"$hf" track "${test_clips[@]}" --method dsm --bootstrap 50 --model "$OUT/speaker.hface" \
  --out "$OUT/landmarks-dsm" --overlay
echo "== hierarchical model (model 2) from the training clips, and its mode images"
# build trains the speech-driven synthesis (HMCM, SAM) too: a demo-sized one
# (fewer states than the thesis's 120 for a few clips).
"$hf" build "$corpus" --clips "$train_list" -o "$OUT/speaker.hface" \
  --states "${DEMO_STATES:-40}" --clusters "${DEMO_STATES:-40}"
"$hf" inspect "$OUT/speaker.hface"
"$hf" modes "$OUT/speaker.hface" -o "$OUT/modes"

echo "== speech-driven synthesis evaluated on the test clips"
"$hf" eval --corpus "$corpus" --train "$train_list" --test "$test_list" --model "$OUT/speaker.hface" \
  --landmarks "$OUT/landmarks" --report "$OUT/eval" --keep-synth

echo "== resynthesis of the test clips (the upper bound of re-dubbing) and the lip-sync judge"
# With the thesis tracker's landmarks: on the synthetic speaker dlib loses
# the mouth for a few frames of wide opening (31 px off), DSM stays < 8 px.
mkdir -p "$OUT/resynth"
: > "$OUT/resynth/psnr.jsonl"
: > "$OUT/resynth/pairs.txt"
for clip in "${test_clips[@]}"; do
  id=$(basename "${clip%.*}")
  "$hf" resynth --model "$OUT/speaker.hface" "$clip" --landmarks "$OUT/landmarks-dsm" \
    -o "$OUT/resynth/$id.mp4" --psnr "$OUT/resynth/psnr.jsonl" --strip "$OUT/resynth/$id-strip.png"
  echo "$clip $OUT/resynth/$id.mp4" >> "$OUT/resynth/pairs.txt"
done
"$hf" judge --pairs "$OUT/resynth/pairs.txt" -o "$OUT/resynth/judge.jsonl"
cat "$OUT/resynth/judge.jsonl"

echo "== expressions: model 1 (eyes and brows) and keyframes through gst-launch (keyframesrc ! hierrecon)"
"$hf" build "$corpus" --clips "$train_list" --layout model1 --no-synth -o "$OUT/speaker-m1.hface"
bash pipelines/expressions.sh "$OUT/speaker-m1.hface" data/keyframes/expressions.json "$OUT/expressions.mp4"
# The showcase clip: the first test clip with a face in every frame (GRID
# bbizzn, for one, starts with 12 undecodable grey frames).
showcase=${test_clips[0]}
for clip in "${test_clips[@]}"; do
  id=$(basename "${clip%.*}")
  if ! grep -q " none " "$OUT/landmarks-dsm/$id.landmarks"; then showcase=$clip; break; fi
done
"$hf" render --model "$OUT/speaker-m1.hface" --blink --seed 7 --background "$showcase" \
  --landmarks "$OUT/landmarks-dsm" -o "$OUT/blinking.mp4"
echo "== done: results in $OUT (overlay videos in $OUT/landmarks-dsm/overlay, modes in $OUT/modes/index.html,"
echo "   resynthesised clips and before/after strips in $OUT/resynth, expression videos $OUT/expressions.mp4, $OUT/blinking.mp4)"
