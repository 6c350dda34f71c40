#!/usr/bin/python3
"""Mouth opening against loudness for re-dubs driven by another voice
(bench/other_voice.sh): reads landmark files (hierface track) of re-dubbed
videos and the features CSV (hierface features) of the speech that drove
them, and prints per clip and per group the Pearson r of the opening and the
log energy c0, the opening in the quietest 15 % of frames, and the speech
PCA inputs' s.d. relative to the model's training speech.

  other_voice.py ROWS.tsv
ROWS.tsv: group<TAB>id<TAB>landmarks<TAB>features.csv<TAB>speech-pca.csv
"""
import sys

import numpy as np


def landmarks(path):
    rows = []
    for line in open(path):
        f = line.split()
        if not f or not f[0].isdigit():
            continue
        if f[3] == "none":
            rows.append(None)
            continue
        rows.append(np.array(f[4:4 + 136], float).reshape(68, 2))
    return rows


def opening(points):
    """Inner-lip gap over the eye distance (the judge's measure)."""
    gap = np.mean([np.linalg.norm(points[a] - points[b]) for a, b in ((61, 67), (62, 66), (63, 65))])
    return gap / np.linalg.norm(points[36] - points[45])


def features(path):
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data[:, 1:]  # drop the time column


def main():
    groups = {}
    for line in open(sys.argv[1]):
        group, cid, lm, feat, pca = line.rstrip("\n").split("\t")
        pts = landmarks(lm)
        c0 = features(feat)[:, 0]
        bm = features(pca)
        # 50 Hz speech frames to 25 Hz video frames: mean of each pair.
        n = min(len(pts), len(c0) // 2)
        loud = c0[: 2 * n].reshape(n, 2).mean(axis=1)
        op = np.array([opening(p) if p is not None else np.nan for p in pts[:n]])
        ok = np.isfinite(op)
        r = np.corrcoef(op[ok], loud[ok])[0, 1]
        quiet = loud <= np.quantile(loud, 0.15)
        g = groups.setdefault(group, {"r": [], "quiet": [], "all": [], "bm_sd": []})
        g["r"].append(r)
        g["quiet"].extend(op[quiet & ok])
        g["all"].extend(op[ok])
        g["bm_sd"].append(bm.std(axis=0))
        print(f"{group:10s} {cid:12s} frames {n:4d}  r(opening, loudness) {r:6.3f}  "
              f"opening quiet {np.nanmean(op[quiet]):.3f} all {np.nanmean(op):.3f}")
    print()
    for name, g in groups.items():
        q, a = np.array(g["quiet"]), np.array(g["all"])
        sd = np.mean(g["bm_sd"], axis=0)
        print(f"{name:10s} clips {len(g['r']):3d}  mean r(opening, loudness) {np.mean(g['r']):.3f}  "
              f"opening in the quietest 15 %: mean {q.mean():.3f} s.d. {q.std():.3f} (all frames {a.mean():.3f})  "
              f"speech-PCA input s.d. per mode: {' '.join(f'{x:.2f}' for x in sd)}")


if __name__ == "__main__":
    main()
