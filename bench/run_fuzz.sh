#!/usr/bin/env bash
# Fuzzes the readers of the files users exchange (landmark files, model
# files) with libFuzzer + AddressSanitizer, seeded from real files.
# Not part of CI. Usage: bench/run_fuzz.sh [seconds-per-target] [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-120}
BUILD=${2:-build}
OUT=${FUZZ_OUT:-build-fuzz}
mkdir -p "$OUT"

inc=(-Ilib/core/include -Ilib/io/include -isystem /usr/include/eigen3 -I/usr/include/hdf5/serial)
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
hdf5_lib=$(pkg-config --libs hdf5-serial 2>/dev/null || echo "-L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5")

clang++ "${flags[@]}" "${inc[@]}" fuzz/fuzz_landmark_file.cpp lib/core/src/*.cpp -o "$OUT/fuzz_landmark_file"
clang++ "${flags[@]}" "${inc[@]}" fuzz/fuzz_model_file.cpp lib/core/src/*.cpp lib/io/src/*.cpp $hdf5_lib \
  -o "$OUT/fuzz_model_file"

# Seed corpora from real files: landmark and model files the test suite wrote.
mkdir -p "$OUT/corpus_landmarks" "$OUT/corpus_models"
seed_from() {  # seed_from PATTERN DIR: copy up to 20 matching files under unique names
  local i=0
  while IFS= read -r f; do cp "$f" "$2/seed-$i"; i=$((i + 1)); done \
    < <(find "$BUILD" /tmp/tests -name "$1" -size -2M 2>/dev/null | head -20)
}
seed_from '*.landmarks' "$OUT/corpus_landmarks"
seed_from '*.hface' "$OUT/corpus_models"
[ -n "$(ls -A "$OUT/corpus_landmarks")" ] || printf 'hierface-landmarks 1\nframes 0\n' > "$OUT/corpus_landmarks/seed"

for t in landmark_file model_file; do
  corpus=$OUT/corpus_${t%_file}s
  echo "== fuzz_$t for ${SECONDS_PER_TARGET}s (corpus $(ls "$corpus" | wc -l) files)"
  # HDF5 keeps internal free lists that LeakSanitizer reports as leaks on
  # every file it opens, so leak detection is off for the model target.
  leaks=1; [ "$t" = model_file ] && leaks=0
  "$OUT/fuzz_$t" -max_total_time="$SECONDS_PER_TARGET" -max_len=65536 -print_final_stats=1 -detect_leaks=$leaks -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$OUT/crash-$t-" "$corpus" 2>&1 | grep -E 'stat::number_of_executed_units|ERROR|SUMMARY|Done' || true
done
