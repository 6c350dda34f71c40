#!/bin/sh
# Resynthesis on the GRID s1 test split (issue 5): every test clip is
# re-rendered from its own appearance parameters (`hierface resynth`) and
# judged against its original in one `hierface judge` run together with
# the two reference baselines of bench/judge_baselines.sh:
#   resynth:  original vs its resynthesis (the upper bound of re-dubbing);
#   reencode: original vs its x264 crf-23 re-encode (preset medium);
#   other:    test clip i vs test clip i+1 (a real mouth saying something else).
# Face PSNR is measured by resynth over the pixels its face replaced, for the
# resynthesis and, over the same masks, for both baselines (--compare).
# Prints mean r0 (and the lowest), LMD, best lag, face PSNR (mean and the
# worst clip's), sharpness of the mouth and the inner face and flicker in
# still stretches (hierface judge; SYNTH over the original, docs/method.md
# §13) of each, and the time per clip.
#
#   bench/resynth_eval.sh BUILD_DIR MODEL GRID_DIR LANDMARK_DIR WORK_DIR [RESYNTH OPTIONS...]
#
# e.g. bench/resynth_eval.sh ../build-rel /work/models/grid-m2b.hface ../shared/data/grid/s1 \
#          /work/cache/grid-lm /tmp/resynth-eval --no-parent
# MODEL should be built on GRID_DIR/splits/train.txt. Extra arguments go to
# every `hierface resynth` (--no-parent, --no-filter, --photometric mean ...),
# so variants can be compared with the same baselines. Re-encodes are kept
# in WORK_DIR and reused; nothing is written into GRID_DIR.
set -eu

. "$(dirname "$0")/resynth_inputs.sh"
resynth_inputs resynth_eval test.txt 2,20 "$@"
shift 5
mkdir -p "$work/resynth"

ids=$(grep -v '^[[:space:]]*\(#\|$\)' "$grid/splits/test.txt")
first=$(echo "$ids" | head -n 1)

# Baseline inputs, shared with bench/judge_baselines.sh.
. "$(dirname "$0")/baseline_pairs.sh"
baseline_pairs "$grid" "$work" "$ids" "$work/pairs-reencode.txt" "$work/pairs-other.txt"

# The sentence after each clip (the last wraps to the first), for the
# "other" baseline's face PSNR: the same pairs as pairs-other.txt.
next_of() {
    n=$(echo "$ids" | awk -v id="$1" 'found { print; exit } $0 == id { found = 1 }')
    echo "${n:-$first}"
}

: >"$work/psnr.jsonl"
: >"$work/pairs-resynth.txt"
start=$(date +%s.%N)
for id in $ids; do
    nxt=$(next_of "$id")
    "$tool" resynth --model "$model" --landmarks "$lmdir" "$grid/video/$id.mpg" -o "$work/resynth/$id.mp4" \
        --psnr "$work/psnr.jsonl" --compare "$work/reencode/$id.mp4,$grid/video/$nxt.mpg" "$@" 2>"$work/resynth/$id.log" |
        sed 's/^/  /'
    echo "$grid/video/$id.mpg $work/resynth/$id.mp4" >>"$work/pairs-resynth.txt"
done
mid=$(date +%s.%N)

# One judge run: every video's landmarks are found once.
cat "$work/pairs-resynth.txt" "$work/pairs-reencode.txt" "$work/pairs-other.txt" >"$work/pairs-all.txt"
"$tool" judge --pairs "$work/pairs-all.txt" -o "$work/judge.jsonl"
end=$(date +%s.%N)

python3 - "$work" "$start" "$mid" "$end" "$*" <<'PY'
import json, sys
work, t0, t1, t2, opts = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
def pairs(name):
    return [tuple(l.split()) for l in open(f"{work}/pairs-{name}.txt") if l.strip()]
judged = {}
for l in open(f"{work}/judge.jsonl"):
    if l.strip():
        r = json.loads(l)
        judged[(r["truth"], r["synth"])] = r
psnr = [json.loads(l) for l in open(f"{work}/psnr.jsonl") if l.strip()]
face = {"resynth": [p["psnr_mean"] for p in psnr],
        "reencode": [p["compare"][0]["psnr_mean"] for p in psnr],
        "other": [p["compare"][1]["psnr_mean"] for p in psnr]}
def mean(v):
    v = [x for x in v if x is not None]
    return sum(v) / len(v) if v else float("nan")
print(f"resynth options: {opts or '(defaults)'}; {len(psnr)} clips, "
      f"{sum(p['no_face'] for p in psnr)} frames without a face copied through")
def lowest(v):
    v = [x for x in v if x is not None]
    return min(v) if v else float("nan")
print(f"{'':9s} {'pairs':>5s} {'r0':>6s} {'min r0':>6s} {'LMD':>7s} {'lag':>5s} {'face PSNR':>10s} {'worst':>8s} "
      f"{'sharp mouth':>11s} {'face':>6s} {'flicker':>7s}")
for name in ("resynth", "reencode", "other"):
    rows = [judged[p] for p in pairs(name) if p in judged]
    print(f"{name:9s} {len(rows):5d} {mean([r['r0'] for r in rows]):6.3f} {lowest([r['r0'] for r in rows]):6.3f} "
          f"{mean([r['lmd'] for r in rows]):7.4f} {mean([r['lag'] for r in rows]):5.2f} {mean(face[name]):7.2f} dB "
          f"{lowest(face[name]):5.2f} dB {mean([r.get('sharp_mouth') for r in rows]):11.3f} "
          f"{mean([r.get('sharp_face') for r in rows]):6.3f} {mean([r.get('flicker') for r in rows]):7.3f}")
worst = min(psnr, key=lambda p: p["psnr_mean"] if p["psnr_mean"] is not None else 1e9) if psnr else None
if worst:
    print(f"worst clip: {worst['clip']} face PSNR {worst['psnr_mean']:.2f} dB")
n = max(1, len(psnr))
print(f"targets: resynth r0 >= 0.85 on every clip, LMD <= 0.012, face PSNR >= 28 dB on the worst clip, "
      f"sharpness mouth >= 0.7 and face >= 0.6, flicker <= 1.5")
print(f"time: resynth {(t1 - t0) / n:.1f} s per clip (wall, incl. model load), judge {(t2 - t1) / max(1, len(judged)):.2f} s per pair")
PY
echo "JSON lines in $work"
