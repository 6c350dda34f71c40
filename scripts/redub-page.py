#!/usr/bin/python3
"""Writes the demo page: the re-dubbed videos and their lip-sync judge figures.

usage: redub-page.py --manifest FILE --judge FILE.jsonl [--judge ...] -o index.html
                     [--eval eval/index.html] [--timings FILE] [--corpus TEXT] [--train-clips N]

Manifest: one video per line, "KIND VIDEO SPEECH FOOTAGE" ('#' comments), paths
relative to the manifest's folder. KIND is
  own      SPEECH re-dubbed onto its own clip (SPEECH = FOOTAGE): judged against SPEECH
  cross    SPEECH re-dubbed onto another clip's FOOTAGE: judged against both
  resynth  FOOTAGE re-rendered from its own parameters (the upper bound): against FOOTAGE
Judge lines are `hierface judge` JSON lines; each video needs the line whose
"synth" is VIDEO and whose "truth" is the clip it is judged against. The
page links the videos relative to its own folder. A missing video or judge
line is an error: the page never shows a video without its figures.
Timings: lines "STAGE WALL_S CPU_S" (scripts/run-demo.sh).
"""

import argparse
import html
import json
import os
import sys
import tempfile
from datetime import datetime, timezone

# The speech-driven issue's targets (issue 11, "Measured targets"): own-clip
# re-dubs are judged by their mean, cross re-dubs per comparison.
OWN_R0, OWN_LMD, OWN_LAG = 0.83, 0.013, 0.75
CROSS_SPEECH_R0, CROSS_FOOTAGE_R0 = 0.78, 0.55


class PageError(Exception):
    """Bad input: its message is the one sentence the user sees."""


def read_text(path, what):
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        raise PageError(f"cannot read the {what} {path}: {e.strerror}.")


def read_manifest(path):
    base = os.path.dirname(os.path.abspath(path))
    rows = []
    lines = read_text(path, "manifest").splitlines()
    for no, line in enumerate(lines, 1):
        fields = line.split("#", 1)[0].split()
        if not fields:
            continue
        if len(fields) != 4 or fields[0] not in ("own", "cross", "resynth"):
            raise PageError(f"{path} line {no}: expected 'own|cross|resynth VIDEO SPEECH FOOTAGE'.")
        kind, video, speech, footage = fields
        video, speech, footage = (os.path.join(base, p) for p in (video, speech, footage))
        if not os.path.isfile(video):
            raise PageError(f"{path} line {no}: the video {video} does not exist.")
        rows.append({"kind": kind, "video": video, "speech": speech, "footage": footage, "line": no})
    if not rows:
        raise PageError(f"{path} lists no videos.")
    return rows


def read_judge(paths):
    """{(realpath truth, realpath synth): judge line} over every file."""
    lines = {}
    for path in paths:
        base = os.path.dirname(os.path.abspath(path))
        text = read_text(path, "judge file")
        for no, line in enumerate(text.splitlines(), 1):
            if not line.strip():
                continue
            try:
                j = json.loads(line)
                key = tuple(os.path.realpath(os.path.join(base, j[k])) for k in ("truth", "synth"))
                j["r0"], j["lag"], j["lmd"]  # the figures the page shows
            except (ValueError, KeyError, TypeError):
                raise PageError(f"{path} line {no} is not a hierface judge line (truth, synth, r0, lag, lmd).")
            lines[key] = j
    return lines


def judged(lines, row, against, judge_paths):
    key = (os.path.realpath(row[against]), os.path.realpath(row["video"]))
    if key not in lines:
        raise PageError(f"no judge line compares {row['video']} with {row[against]} "
                        f"(in {', '.join(judge_paths)}).")
    return lines[key]


def clip_id(path):
    return os.path.splitext(os.path.basename(path))[0]


def fmt(v, digits):
    return "–" if v is None else f"{v:.{digits}f}"


def mean(values):
    values = [v for v in values if v is not None]
    return sum(values) / len(values) if values else None


def check(ok, missed=()):
    """A target's verdict cell, naming the figures that miss it when there are
    several; None (an undefined figure) does not meet it."""
    if ok:
        return '<td class="met">met</td>'
    return f'<td class="missed">missed{" (" + ", ".join(missed) + ")" if missed else ""}</td>'


def ge(v, t):
    return v is not None and v >= t


def le(v, t):
    return v is not None and v <= t


def own_verdict(r0, lag, lmd):
    missed = [name for name, ok in (("r0", ge(r0, OWN_R0)), ("|lag|", le(lag, OWN_LAG)), ("LMD", le(lmd, OWN_LMD)))
              if not ok]
    return check(not missed, missed)


def figure_rows(rows, lines, judge_paths):
    """(table row html, per-row comparisons) for every video plus the means."""
    out = []
    own = [r for r in rows if r["kind"] == "own"]
    cross = [r for r in rows if r["kind"] == "cross"]
    resynth = [r for r in rows if r["kind"] == "resynth"]

    def tr(label, against, j, target, ok):
        lag = "–" if j["lag"] is None else f"{j['lag']:+d} (r {fmt(j.get('r_lag'), 3)})"
        verdict = check(ok) if target else "<td></td>"
        return (f"<tr><td>{label}</td><td>{against}</td><td>{fmt(j['r0'], 3)}</td><td>{lag}</td>"
                f"<td>{fmt(j['lmd'], 4)}</td><td>{target}</td>{verdict}</tr>")

    if own:
        out.append('<tr class="group"><th colspan="7">Own clip: its speech onto its own footage</th></tr>')
        js = [judged(lines, r, "speech", judge_paths) for r in own]
        for r, j in zip(own, js):
            name = clip_id(r["speech"])
            out.append(tr(f'<a href="#{name}">{name}</a>', "its real mouth", j, "", None))
        r0 = mean(j["r0"] for j in js)
        lmd = mean(j["lmd"] for j in js)
        lag = mean(None if j["lag"] is None else abs(j["lag"]) for j in js)
        out.append(f'<tr class="mean"><td>mean of {len(js)}</td><td>real mouths</td><td>{fmt(r0, 3)}</td>'
                   f"<td>|lag| {fmt(lag, 2)}</td><td>{fmt(lmd, 4)}</td>"
                   f"<td>r0 ≥ {OWN_R0}, |lag| ≤ {OWN_LAG}, LMD ≤ {OWN_LMD}</td>"
                   f"{own_verdict(r0, lag, lmd)}</tr>")
    if cross:
        out.append('<tr class="group"><th colspan="7">Cross: sentence A\'s speech onto sentence B\'s footage</th></tr>')
        for r in cross:
            name = f"{clip_id(r['speech'])} on {clip_id(r['footage'])}"
            link = f'<a href="#{clip_id(r["video"])}">{name}</a>'
            j = judged(lines, r, "speech", judge_paths)
            out.append(tr(link, f"A's real mouth ({clip_id(r['speech'])})", j, f"r0 ≥ {CROSS_SPEECH_R0}",
                          ge(j["r0"], CROSS_SPEECH_R0)))
            j = judged(lines, r, "footage", judge_paths)
            out.append(tr(link, f"B's own mouth ({clip_id(r['footage'])})", j, f"r0 ≤ {CROSS_FOOTAGE_R0}",
                          le(j["r0"], CROSS_FOOTAGE_R0)))
    if resynth:
        out.append('<tr class="group"><th colspan="7">Reference: resynthesis from the clip\'s own parameters</th></tr>')
        for r in resynth:
            j = judged(lines, r, "footage", judge_paths)
            name = clip_id(r["footage"])
            out.append(tr(f'<a href="#resynth-{name}">{name}</a>', "its real mouth", j, "", None))
    return out


def video_section(rows, lines, judge_paths, page_dir):
    """The videos, one figure each, grouped like the table."""
    out = []
    texts = {
        "own": ("Own-clip re-dubs",
                "Each held-out sentence's speech drives the model's mouth, which replaces the mouth in "
                "the sentence's own footage. The judge compares the re-dub's lip opening with the real one."),
        "cross": ("Cross re-dubs",
                  "Sentence A's speech onto sentence B's footage, the real use of a re-dub. The mouth should "
                  "follow A's speech, and B's old mouth must not show through."),
        "resynth": ("Reference: resynthesis",
                    "The clip re-rendered from its own appearance parameters, analysed frame by frame: the "
                    "best a re-dub with this model can look."),
    }
    for kind in ("own", "cross", "resynth"):
        group = [r for r in rows if r["kind"] == kind]
        if not group:
            continue
        title, text = texts[kind]
        out.append(f"<h2>{title}</h2>\n<p>{text}</p>")
        for r in group:
            src = html.escape(os.path.relpath(r["video"], page_dir))
            if kind == "cross":
                anchor = clip_id(r["video"])
                j = judged(lines, r, "speech", judge_paths)
                jf = judged(lines, r, "footage", judge_paths)
                heading = f"{clip_id(r['speech'])}'s speech on {clip_id(r['footage'])}'s footage"
                caption = (f"r0 {fmt(j['r0'], 3)} against {clip_id(r['speech'])}'s real mouth, "
                           f"{fmt(jf['r0'], 3)} against {clip_id(r['footage'])}'s.")
            else:
                anchor = clip_id(r["footage"]) if kind == "own" else "resynth-" + clip_id(r["footage"])
                j = judged(lines, r, "speech" if kind == "own" else "footage", judge_paths)
                heading = clip_id(r["footage"])
                caption = (f"r0 {fmt(j['r0'], 3)}, best lag {fmt(j['lag'], 0)} frames, "
                           f"LMD {fmt(j['lmd'], 4)} over {j.get('valid', j.get('frames'))} frames.")
            out.append(f'<h3 id="{html.escape(anchor)}">{html.escape(heading)}</h3>\n'
                       f'<video controls preload="metadata" src="{src}"></video>\n'
                       f'<p class="caption">{caption} <a href="{src}">{html.escape(os.path.basename(src))}</a></p>')
    return out


def timings_section(path):
    rows = []
    lines = read_text(path, "timings file").splitlines()
    for no, line in enumerate(lines, 1):
        f = line.split()
        if not f:
            continue
        try:
            rows.append((f[0], float(f[1]), float(f[2])))
        except (IndexError, ValueError):
            raise PageError(f"{path} line {no}: expected 'STAGE WALL_S CPU_S'.")
    body = "".join(f"<tr><td>{html.escape(s)}</td><td>{w:.0f}</td><td>{c:.0f}</td></tr>" for s, w, c in rows)
    total = (f"<tr class=\"mean\"><td>total</td><td>{sum(r[1] for r in rows):.0f}</td>"
             f"<td>{sum(r[2] for r in rows):.0f}</td></tr>")
    return ["<h2>Stage times</h2>", "<p>Seconds of this run (CPU: user + system of every process).</p>",
            f"<table><tr><th>stage</th><th>wall</th><th>CPU</th></tr>{body}{total}</table>"]


STYLE = """body{font-family:sans-serif;margin:2em auto;max-width:60em;line-height:1.4}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}
tr.group th{background:#f0f0f0}tr.mean td{font-weight:bold}td.met{color:#060}td.missed{color:#a00}
video{max-width:100%;width:30em;display:block}p.caption{color:#444;margin-top:.3em}"""


def build_page(args):
    rows = read_manifest(args.manifest)
    lines = read_judge(args.judge)
    page_dir = os.path.dirname(os.path.abspath(args.out))
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             "<title>hierface demo: speech-driven re-dubs</title>", f"<style>{STYLE}</style></head><body>",
             "<h1>hierface demo: speech-driven re-dubs</h1>"]
    about = "Held-out sentences re-dubbed with a model"
    if args.train_clips:
        about += f" built from {html.escape(args.train_clips)} training clips"
    if args.corpus:
        about += f" of {html.escape(args.corpus)}"
    parts.append(f"<p>{about}: the speech-driven nodes (mouth and jaw) follow the new speech "
                 "(<code>hierface redub</code>) and are pasted into the footage; the rest of the face is the "
                 "footage's own. Generated " + datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC") + ".</p>")
    parts.append("<h2>Judge figures</h2>")
    parts.append("<p><code>hierface judge</code> finds dlib's 68 landmarks in every frame of both videos: r0 is "
                 "the correlation of the inner-lip opening at zero lag, best lag the shift (frames, positive = "
                 "re-dub late) that maximises it, LMD the mean mouth landmark distance in eye distances. "
                 "Targets are the speech-driven issue's; the own-clip targets apply to the mean.</p>")
    parts.append("<table><tr><th>video</th><th>judged against</th><th>r0</th><th>best lag</th><th>LMD</th>"
                 "<th>target</th><th></th></tr>")
    parts += figure_rows(rows, lines, args.judge)
    parts.append("</table>")
    parts += video_section(rows, lines, args.judge, page_dir)
    if args.eval:
        href = html.escape(args.eval)
        parts.append(f'<h2>Evaluation report</h2>\n<p><a href="{href}">{href}</a>: every synthesis method and '
                     "baseline scored on the held-out sentences' trajectories (<code>hierface eval</code>).</p>")
    if args.timings:
        parts += timings_section(args.timings)
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_atomically(path, text):
    """A reader never sees half a page: write beside it, then rename."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".index.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--manifest", required=True, help="videos: lines KIND VIDEO SPEECH FOOTAGE")
    p.add_argument("--judge", required=True, action="append", help="hierface judge JSONL (repeatable)")
    p.add_argument("-o", "--out", required=True, help="the page to write (atomically)")
    p.add_argument("--eval", help="link to the hierface eval report, relative to the page")
    p.add_argument("--timings", help="stage times: lines STAGE WALL_S CPU_S")
    p.add_argument("--corpus", help="what the clips are, for the introduction")
    p.add_argument("--train-clips", help="number of training clips, for the introduction")
    args = p.parse_args()
    try:
        write_atomically(args.out, build_page(args))
    except PageError as e:
        print(f"redub-page: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"redub-page: cannot write {args.out}: {e.strerror}.", file=sys.stderr)
        return 1
    print(f"redub-page: wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
