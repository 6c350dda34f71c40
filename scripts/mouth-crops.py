#!/usr/bin/python3
"""Zoomed mouth crops of the same frames from several videos of one clip, side by side.

    scripts/mouth-crops.py LANDMARKS OUT.png FRAME[,FRAME...] VIDEO [VIDEO...]

Each video is decoded to RGB with gst-launch-1.0 (the clips' own reader is
not needed for a picture); the mouth box (landmarks 48-67 of the first video's landmark file,
padded 20 %, the box of docs/method.md section 13) of each frame is cut from every video and
enlarged 4x with nearest-neighbour sampling, so pixels stay visible. Rows are frames, columns
videos in the order given (e.g. original / today / new). Writes a PNG with zlib only.
"""
import os
import struct
import subprocess
import sys
import tempfile
import zlib

import numpy as np

ZOOM, GAP = 4, 6


def decode(path, size):
    w, h = size
    with tempfile.NamedTemporaryFile(suffix=".rgb") as tmp:
        subprocess.run(["gst-launch-1.0", "-q", "filesrc", f"location={path}", "!", "decodebin", "!",
                        "videoconvert", "!", "video/x-raw,format=RGB", "!", "filesink", f"location={tmp.name}"],
                       check=True)
        raw = np.fromfile(tmp.name, np.uint8)
    n = raw.size // (w * h * 3)
    return raw[: n * w * h * 3].reshape(n, h, w, 3)


def landmarks(path):
    size, pts = None, {}
    for line in open(path):
        f = line.split()
        if f and f[0] == "size":
            size = (int(f[1]), int(f[2]))
        elif f and f[0].isdigit() and len(f) == 140 and f[3] != "none":
            pts[int(f[0])] = np.array(f[4:], float).reshape(68, 2)
    return size, pts


def png(path, img):
    h, w, _ = img.shape
    rows = b"".join(b"\x00" + img[y].tobytes() for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    size, pts = landmarks(sys.argv[1])
    frames = [int(x) for x in sys.argv[3].split(",")]
    videos = [decode(v, size) for v in sys.argv[4:]]
    # One box for all rows: the union of the frames' padded mouth boxes.
    boxes = []
    for t in frames:
        m = pts[t][48:68]
        lo, hi = m.min(0), m.max(0)
        pad = 0.2 * (hi - lo)
        boxes.append((np.floor(lo - pad), np.ceil(hi + pad)))
    x0, y0 = np.min([b[0] for b in boxes], 0).astype(int)
    x1, y1 = np.max([b[1] for b in boxes], 0).astype(int)
    cw, ch = (x1 - x0 + 1) * ZOOM, (y1 - y0 + 1) * ZOOM
    out = np.full((len(frames) * (ch + GAP) - GAP, len(videos) * (cw + GAP) - GAP, 3), 255, np.uint8)
    for r, t in enumerate(frames):
        for c, v in enumerate(videos):
            crop = v[t, y0:y1 + 1, x0:x1 + 1].repeat(ZOOM, 0).repeat(ZOOM, 1)
            out[r * (ch + GAP):r * (ch + GAP) + ch, c * (cw + GAP):c * (cw + GAP) + cw] = crop
    png(sys.argv[2], out)


if __name__ == "__main__":
    main()
