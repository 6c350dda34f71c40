#!/usr/bin/env bash
# The main job on the built-in default data: installs, builds, makes the
# default model from the training clips, re-dubs held-out test sentences
# (each onto its own clip, and one sentence's speech onto another's footage),
# judges every re-dub against the real mouth and writes $OUT/index.html with
# the videos and their figures. GRID s1 when ../shared/data/grid/s1 is
# beside the clone (or under $HIERFACE_DATA), else a generated synthetic
# speaker. Results go to $OUT (default build/demo).
# Environment:
#   DEMO_CLIPS  training clips (default 20: the first of splits/train.txt; "all" = the whole split,
#               and every clean test sentence is re-dubbed)
#   DEMO_TEST   held-out sentences re-dubbed (default 3; with DEMO_CLIPS=all every clean one)
#   DEMO_STATES HMCM states and SAM clusters (default 40, sized for 20 clips)
#   DEMO_FULL=1 also the older tour: features check, thesis tracker with overlays, mode images,
#               model-1 expression and blinking videos
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

# Stage timer: wall and CPU (user + system of finished children, from
# `times`) per stage, printed as each stage ends and as a table at the end.
declare -a stage_rows=()
stage_name= stage_wall0= stage_cpu0=
# `times` runs in this shell (a command substitution would ask a subshell).
times_file=$(mktemp); trap 'rm -f "$times_file" "$times_file.cpu"' EXIT
cpu_now() { times > "$times_file"; awk 'NR == 2 { n = split($0, f, " "); s = 0
  for (i = 1; i <= n; i++) { split(f[i], t, "m"); s += t[1] * 60 + t[2] } printf "%.1f", s }' "$times_file"; }
stage_end() {
  [ -n "$stage_name" ] || return 0
  local wall cpu
  local now cpu1
  now=$(date +%s.%N); cpu_now > "$times_file.cpu"; cpu1=$(cat "$times_file.cpu")
  wall=$(awk -v a="$stage_wall0" -v b="$now" 'BEGIN { printf "%.1f", b - a }')
  cpu=$(awk -v a="$stage_cpu0" -v b="$cpu1" 'BEGIN { printf "%.1f", b - a }')
  echo "   ($stage_name: ${wall} s wall, ${cpu} s CPU)"
  stage_rows+=("$stage_name $wall $cpu")
  stage_name=
}
stage() {
  stage_end
  stage_name=$1; shift
  stage_wall0=$(date +%s.%N)
  cpu_now > "$times_file.cpu"; stage_cpu0=$(cat "$times_file.cpu")
  echo "== $*"
}

stage install "installing Debian packages (scripts/install-deps.sh)"
bash scripts/install-deps.sh
stage build "building"
BUILD=$(realpath -m "${BUILD:-build}")
# Without debug info (-O2 as the default build, no -g): on a fresh 2-core machine -g is 27 % of
# the compile (these targets: 1998 s CPU with it, 1467 s without), and the demo needs no
# debugger. A build folder set up earlier keeps its own options.
[ -f "$BUILD/build.ninja" ] || meson setup "$BUILD" . -Ddebug=false
# Only what the demo runs (the tool, the plugin, the HDF5 module): the tests
# and benchmarks are a quarter of a fresh build's compiles (scripts/test.sh builds them).
meson compile -C "$BUILD" hierface:executable gsthierface hierface-hdf5
hf="$BUILD/tools/hierface"
export GST_PLUGIN_PATH="$BUILD/plugins${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
stage_end

OUT=$(realpath -m "${OUT:-$BUILD/demo}")
mkdir -p "$OUT"
grid=${HIERFACE_DATA:-$root/../shared/data}/grid/s1
landmark_args=()
if [ -d "$grid/video" ]; then
  corpus=$(realpath "$grid") label="GRID speaker s1 ($(realpath "$grid"))"
  echo "== corpus: $label"
else
  corpus=$OUT/synthetic label="the synthetic speaker (GRID not found at $grid)"
  stage synthetic "corpus: generating $label"
  # 20 clips: every 10th is held out, so two test sentences for the cross re-dub.
  [ -f "$corpus/splits/test.txt" ] || "$hf" synthetic "$corpus" --clips 20 --seed 1
  # Its exact landmarks: dlib loses the drawn mouth on wide openings.
  landmark_args=(--landmarks "$corpus/truth")
fi
clip_of() { ls "$corpus"/video/"$1".* | head -n 1; }

n=${DEMO_CLIPS:-20}
train_list=$OUT/train.txt test_list=$OUT/test.txt
if [ "$n" = all ]; then
  grep -v '^#' "$corpus/splits/train.txt" | sed '/^$/d' > "$train_list"
else
  grep -v '^#' "$corpus/splits/train.txt" | sed '/^$/d' | head -n "$n" > "$train_list"
fi

stage landmarks "landmarks of the held-out sentences (dlib), keeping clips with a face in every frame"
# A showcase clip must be clean: GRID bbizzn, for one, starts with 12
# undecodable grey frames (no face). Candidates are tracked in split order
# until DEMO_TEST clean ones are found (all of them with DEMO_CLIPS=all).
want=${DEMO_TEST:-3}
[ "$n" = all ] && want=1000000
lm=$OUT/landmarks
mkdir -p "$lm"
: > "$test_list"
clean=0
while read -r id && [ "$clean" -lt "$want" ]; do
  [ -n "$id" ] && [ "${id:0:1}" != "#" ] || continue
  if [ ${#landmark_args[@]} -gt 0 ]; then
    cp "$corpus/truth/$id.landmarks" "$lm/$id.landmarks"
  else
    "$hf" track "$(clip_of "$id")" --method dlib --out "$lm" > /dev/null
  fi
  # Landmark files mark a frame without a face with the method "none".
  if awk '!/^#/ && $4 == "none" { bad = 1 } END { exit !bad }' "$lm/$id.landmarks"; then
    echo "$id: skipped (frames without a face)"
  else
    echo "$id" >> "$test_list"; clean=$((clean + 1))
  fi
done < <(grep -v '^#' "$corpus/splits/test.txt")
[ "$clean" -ge 2 ] || { echo "run-demo: fewer than two clean test clips in $corpus; cannot show a cross re-dub." >&2; exit 1; }
mapfile -t test_ids < "$test_list"
echo "held out: ${test_ids[*]}"

stage model "the default model from $(wc -l < "$train_list") training clips: speech PCA, hierarchical model 2, speech-driven synthesis"
"$hf" speech "$corpus" --clips "$train_list" --standardise -o "$OUT/speaker.hface"
# build trains the speech-driven synthesis too: a demo-sized one (fewer
# HMCM states and SAM clusters than the thesis's 120 for a few clips).
"$hf" build "$corpus" --clips "$train_list" "${landmark_args[@]}" -o "$OUT/speaker.hface" \
  --states "${DEMO_STATES:-40}" --clusters "${DEMO_STATES:-40}"

stage redub "re-dubs: each held-out sentence onto its own clip, and each onto the next one's footage"
# One pairs file, one model load. Cross: sentence i's speech onto sentence
# i+1's footage (cyclically), judged against i's real mouth (it should
# follow) and against i+1's (the old mouth must not show through).
mkdir -p "$OUT/redub" "$OUT/cross"
jobs=$OUT/redub/jobs.txt manifest=$OUT/manifest.txt pairs=$OUT/judge-pairs.txt
: > "$jobs"; : > "$manifest"; : > "$pairs"
count=${#test_ids[@]}
for ((i = 0; i < count; i++)); do
  a=${test_ids[i]} b=${test_ids[(i + 1) % count]}
  A=$(clip_of "$a") B=$(clip_of "$b")
  echo "$A $A $OUT/redub/$a.mp4 $lm/$a.landmarks" >> "$jobs"
  echo "own redub/$a.mp4 $A $A" >> "$manifest"
  echo "$A $OUT/redub/$a.mp4" >> "$pairs"
  echo "$A $B $OUT/cross/$a-on-$b.mp4 $lm/$b.landmarks" >> "$jobs"
  echo "cross cross/$a-on-$b.mp4 $A $B" >> "$manifest"
  echo "$A $OUT/cross/$a-on-$b.mp4" >> "$pairs"
  echo "$B $OUT/cross/$a-on-$b.mp4" >> "$pairs"
done
"$hf" redub --model "$OUT/speaker.hface" --pairs "$jobs"

stage resynth "resynthesis of the held-out clips from their own parameters (the upper bound of a re-dub)"
mkdir -p "$OUT/resynth"
for id in "${test_ids[@]}"; do
  A=$(clip_of "$id")
  "$hf" resynth --model "$OUT/speaker.hface" "$A" --landmarks "$lm" -o "$OUT/resynth/$id.mp4"
  echo "resynth resynth/$id.mp4 $A $A" >> "$manifest"
  echo "$A $OUT/resynth/$id.mp4" >> "$pairs"
done

stage judge "lip-sync judge (dlib on both videos) of every re-dub"
"$hf" judge --pairs "$pairs" -o "$OUT/judge.jsonl"
cat "$OUT/judge.jsonl"

stage eval "hierface eval: every method and baseline on the held-out sentences' trajectories"
"$hf" eval --corpus "$corpus" --train "$train_list" --test "$test_list" --model "$OUT/speaker.hface" \
  --landmarks "$lm" --report "$OUT/eval" --keep-synth

if [ "${DEMO_FULL:-0}" = 1 ]; then
  stage tour "the rest of the tour: features check, thesis tracker, modes, model-1 expressions"
  mkdir -p "$OUT/features"
  for id in "${test_ids[@]}"; do
    clip=$(clip_of "$id")
    "$hf" features "$clip" -o "$OUT/features/$id.csv"
    cli_frames=$(( $(wc -l < "$OUT/features/$id.csv") - 1 ))
    bash pipelines/features.sh "$clip" "$OUT/features/$id.f32" cmn=utterance
    gst_frames=$(( $(stat -c %s "$OUT/features/$id.f32") / (4 * 13) ))
    echo "$id: hierface features $cli_frames frames, gst-launch mfcc $gst_frames frames"
    [ "$cli_frames" = "$gst_frames" ]
  done
  mapfile -t test_clips < <(for id in "${test_ids[@]}"; do clip_of "$id"; done)
  # The thesis tracker goes into its own model file: it is not part of the default model.
  cp "$OUT/speaker.hface" "$OUT/speaker-dsm.hface"
  "$hf" track "${test_clips[@]}" --method dsm --bootstrap 50 --model "$OUT/speaker-dsm.hface" \
    --out "$OUT/landmarks-dsm" --overlay
  "$hf" modes "$OUT/speaker.hface" -o "$OUT/modes"
  "$hf" build "$corpus" --clips "$train_list" "${landmark_args[@]}" --layout model1 --no-synth -o "$OUT/speaker-m1.hface"
  bash pipelines/expressions.sh "$OUT/speaker-m1.hface" data/keyframes/expressions.json "$OUT/expressions.mp4"
  "$hf" render --model "$OUT/speaker-m1.hface" --blink --seed 7 --background "${test_clips[0]}" \
    --landmarks "$lm" -o "$OUT/blinking.mp4"
fi

stage_end
printf '%s\n' "${stage_rows[@]}" > "$OUT/timings.txt"
/usr/bin/python3 scripts/redub-page.py --manifest "$manifest" --judge "$OUT/judge.jsonl" \
  --timings "$OUT/timings.txt" --corpus "$label" --train-clips "$(wc -l < "$train_list")" \
  --eval eval/index.html -o "$OUT/index.html"

echo "== stage times (s)"
awk 'BEGIN { printf "%-10s %8s %8s\n", "stage", "wall", "CPU" } { printf "%-10s %8.1f %8.1f\n", $1, $2, $3; w += $2; c += $3 }
  END { printf "%-10s %8.1f %8.1f\n", "total", w, c }' "$OUT/timings.txt"
echo "== done: open $OUT/index.html (re-dubs in $OUT/redub and $OUT/cross, judge figures in $OUT/judge.jsonl)"
