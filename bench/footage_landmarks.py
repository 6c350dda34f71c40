"""A hierface landmark file for a resized copy of its clip (bench/footage_variants.sh):

    footage_landmarks.py SRC.landmarks SCALE CLIP_NAME DST.landmarks

Points are mapped pixel centre to pixel centre, x' = (x + 0.5)·s − 0.5 with s
the copy's size over the original's per axis (the size line is SCALE times
the original's, rounded, as videoscale does); the clip line names the copy.
Missing points ("nan") and every other line are kept. Written atomically."""
import os
import sys


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    src, scale, clip, dst = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
    width = height = sx = sy = None
    out = []
    for line in open(src).read().splitlines():
        f = line.split()
        if f and f[0] == "size":
            width, height = int(f[1]), int(f[2])
            w, h = round(width * scale), round(height * scale)
            sx, sy = w / width, h / height
            out.append(f"size {w} {h}")
        elif f and f[0] == "clip":
            out.append("clip " + clip)
        elif f and f[0].isdigit() and len(f) > 4 and (len(f) - 4) % 2 == 0:
            if sx is None:
                sys.exit(f"{src}: a frame line comes before the size line.")
            xy = [float(v) for v in f[4:]]
            moved = [(v + 0.5) * (sx if i % 2 == 0 else sy) - 0.5 for i, v in enumerate(xy)]
            out.append(" ".join(f[:4] + ["nan" if v != v else f"{v:.3f}" for v in moved]))
        else:
            out.append(line)
    tmp = dst + ".part"
    with open(tmp, "w") as fh:
        fh.write("\n".join(out) + "\n")
    os.replace(tmp, dst)


if __name__ == "__main__":
    main()
