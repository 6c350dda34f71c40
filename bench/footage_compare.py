"""Face PSNR and upper-face SSIM of resynthesis runs (bench/footage_eval.sh):

    footage_compare.py RUN.jsonl                    one run's means and worst clip
    footage_compare.py REFERENCE.jsonl RUN.jsonl...  each run against the reference

Runs are `hierface resynth --psnr` lines; clips are matched by file name
without extension (a variant's lbbk1s.mp4 is the reference's lbbk1s.mp4 or
.mpg), a clip listed twice counts once (its last line). Against a reference
only the clips both runs have count; "worst" is the clip that lost most."""
import json
import os
import sys


def load(path):
    rows = {}
    for line in open(path):
        if line.strip():
            r = json.loads(line)
            rows[os.path.splitext(os.path.basename(r["clip"]))[0]] = r
    if not rows:
        sys.exit(f"{path}: no clips.")
    return rows


def mean(rows, ids, key):
    return sum(rows[i][key] for i in ids) / len(ids)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    name = lambda p: os.path.splitext(os.path.basename(p))[0]
    ref = load(sys.argv[1])
    if len(sys.argv) == 2:
        ids = sorted(ref)
        worst = min(ids, key=lambda i: ref[i]["psnr_mean"])
        print(f"{name(sys.argv[1])}: {len(ids)} clips, face PSNR {mean(ref, ids, 'psnr_mean'):.2f} dB "
              f"(worst {worst} {ref[worst]['psnr_mean']:.2f}), upper-face SSIM {mean(ref, ids, 'upper_ssim_mean'):.3f} "
              f"(lowest {min(ref[i]['upper_ssim_mean'] for i in ids):.3f})")
        return
    for path in sys.argv[2:]:
        run = load(path)
        ids = sorted(i for i in run if i in ref)
        if not ids:
            print(f"{name(path)}: no clip in common with {name(sys.argv[1])}")
            continue
        worst = min(ids, key=lambda i: run[i]["psnr_mean"] - ref[i]["psnr_mean"])
        p, pr = mean(run, ids, "psnr_mean"), mean(ref, ids, "psnr_mean")
        s, sr = mean(run, ids, "upper_ssim_mean"), mean(ref, ids, "upper_ssim_mean")
        print(f"{name(path)}: {len(ids)} clips, face PSNR {p:.2f} dB ({p - pr:+.2f} vs {pr:.2f}; worst {worst} "
              f"{run[worst]['psnr_mean'] - ref[worst]['psnr_mean']:+.2f}), upper-face SSIM {s:.3f} (vs {sr:.3f})")


if __name__ == "__main__":
    main()
