#!/usr/bin/env bash
# Another speaker's voice driving the s1 model (issue 11, thesis §13.2):
#   bench/other_voice.sh BUILD MODEL GRID_DIR LANDMARK_DIR VOICE_DIR WORK
# Re-dubs every WAV of VOICE_DIR (e.g. ../shared/data/speech/ljspeech) and,
# for reference, the speech of the first 5 GRID test sentences onto the same
# clean GRID test clip (--fit loop), tracks the re-dubs with dlib and prints
# (bench/other_voice.py) the mouth-opening-vs-loudness correlation, the
# opening in the quietest frames, and how far the voice's speech-PCA inputs
# spread against the model's own speaker (s.d. 1 = as in training, after the
# model's CMN and standardisation). The real s1 clips' own correlation is
# printed as group "s1-real".
set -euo pipefail
build=$(realpath "$1") model=$(realpath "$2") grid=$(realpath "$3") lm=$(realpath "$4") voice=$(realpath "$5")
work=$(realpath -m "$6")
hf=$build/tools/hierface
export GST_PLUGIN_PATH=$build/plugins
mkdir -p "$work"
ids=$(grep -v '^#' "$grid/splits/test.txt" | sed '/^$/d')
# The background: the first test clip with a face in every frame.
bg=
for id in $ids; do
  if ! awk '$1 ~ /^[0-9]+$/ && $4 == "none" { found = 1 } END { exit !found }' "$lm/$id.landmarks"; then bg=$id; break; fi
done
[ -n "$bg" ] || { echo "other_voice: no test clip with a face in every frame" >&2; exit 1; }
: >"$work/jobs.txt"; : >"$work/rows.tsv"
add() {  # group id audio
  echo "$3 $grid/video/$bg.mpg $work/$1-$2.mp4" >>"$work/jobs.txt"
  "$hf" features "$3" -o "$work/$1-$2.features.csv"
  "$hf" features "$3" --model "$model" -o "$work/$1-$2.pca.csv"
  printf '%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$work/lm/$1-$2.landmarks" "$work/$1-$2.features.csv" \
    "$work/$1-$2.pca.csv" >>"$work/rows.tsv"
}
for wav in "$voice"/*.wav; do add voice "$(basename "${wav%.wav}")" "$wav"; done
for id in $(echo "$ids" | head -n 5); do
  [ "$id" = "$bg" ] || add s1-redub "$id" "$grid/video/$id.mpg"
done
"$hf" redub --model "$model" --pairs "$work/jobs.txt" --fit loop
"$hf" track "$work"/*.mp4 --method dlib --out "$work/lm"
for id in $(echo "$ids" | head -n 5); do
  "$hf" features "$grid/video/$id.mpg" -o "$work/real-$id.features.csv"
  "$hf" features "$grid/video/$id.mpg" --model "$model" -o "$work/real-$id.pca.csv"
  printf '%s\t%s\t%s\t%s\t%s\n' s1-real "$id" "$lm/$id.landmarks" "$work/real-$id.features.csv" \
    "$work/real-$id.pca.csv" >>"$work/rows.tsv"
done
/usr/bin/python3 "$(dirname "$0")/other_voice.py" "$work/rows.tsv" | tee "$work/summary.txt"
