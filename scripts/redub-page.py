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
Timings: lines "STAGE WALL_S CPU_S" (scripts/run-demo.sh). The page is
laid out like the command line's reports (reports/hfreport.py: a 1200 px
window, numbers that never wrap); it draws no figures (no matplotlib needed).
"""

import argparse
import html
import json
import os
import sys
from datetime import datetime, timezone

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "reports"))
import hfreport  # noqa: E402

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
        return (f'<tr><td class="nowrap">{label}</td><td>{against}</td><td class="num">{fmt(j["r0"], 3)}</td>'
                f'<td class="num">{lag}</td><td class="num">{fmt(j["lmd"], 4)}</td><td>{target}</td>{verdict}</tr>')

    if own:
        out.append('<tr class="group"><th colspan="7">Own clip: its speech onto its own footage</th></tr>')
        js = [judged(lines, r, "speech", judge_paths) for r in own]
        for r, j in zip(own, js):
            name = clip_id(r["speech"])
            out.append(tr(f'<a href="#{name}">{name}</a>', "its real mouth", j, "", None))
        r0 = mean(j["r0"] for j in js)
        lmd = mean(j["lmd"] for j in js)
        lag = mean(None if j["lag"] is None else abs(j["lag"]) for j in js)
        out.append(f'<tr class="mean"><td>mean of {len(js)}</td><td>real mouths</td><td class="num">{fmt(r0, 3)}</td>'
                   f'<td class="num">|lag| {fmt(lag, 2)}</td><td class="num">{fmt(lmd, 4)}</td>'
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
        out.append(f'<h2>{title}</h2>\n<p>{text}</p>\n<div class="videos">')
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
            out.append(f'<figure><h3 id="{html.escape(anchor)}">{html.escape(heading)}</h3>\n'
                       f'<video controls preload="metadata" src="{src}"></video>\n'
                       f'<figcaption>{caption} <a href="{src}">{html.escape(os.path.basename(src))}</a></figcaption>'
                       "</figure>")
        out.append("</div>")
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
    table = hfreport.table(["stage", "wall", "CPU"], [[s, "%.0f" % w, "%.0f" % c] for s, w, c in rows] +
                           [["total", "%.0f" % sum(r[1] for r in rows), "%.0f" % sum(r[2] for r in rows)]])
    return ["<h2>Stage times</h2>", "<p>Seconds of this run (CPU: user + system of every process).</p>",
            table.replace("<tr><td>total</td>", '<tr class="mean"><td>total</td>')]


# This page's rules, after hfreport's (a 1200 px window, tables, numbers that never wrap).
STYLE = """
tr.group th { background: #e8e8e8; text-align: left; }
tr.mean td { font-weight: bold; }
td.met { color: #060; }
td.missed { color: #a00; }
.videos { display: flex; flex-wrap: wrap; gap: 12px; }
.videos figure { margin: 0; width: calc(50% - 6px); }
.videos h3 { margin: 0.6em 0 0.3em; font-size: 1em; }
video { width: 100%; display: block; background: #000; }
figcaption { color: #444; margin-top: 0.3em; font-size: 0.9em; }
"""


def build_page(args):
    rows = read_manifest(args.manifest)
    lines = read_judge(args.judge)
    page_dir = os.path.dirname(os.path.abspath(args.out))
    parts = []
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
    parts.append('<div class="wide"><table><tr><th>video</th><th>judged against</th><th class="num">r0</th>'
                 '<th class="num">best lag</th><th class="num">LMD</th><th>target</th><th></th></tr>')
    parts += figure_rows(rows, lines, args.judge)
    parts.append("</table></div>")
    parts += video_section(rows, lines, args.judge, page_dir)
    if args.eval:
        href = html.escape(args.eval)
        parts.append(f'<h2>Evaluation report</h2>\n<p><a href="{href}">{href}</a>: every synthesis method and '
                     "baseline scored on the held-out sentences' trajectories (<code>hierface eval</code>).</p>")
    if args.timings:
        parts += timings_section(args.timings)
    return parts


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
        hfreport.write_page(os.path.dirname(os.path.abspath(args.out)), "hierface demo: speech-driven re-dubs",
                            build_page(args), name=os.path.basename(args.out), css=STYLE)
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
