#!/usr/bin/python3
"""scripts/redub-page.py, the demo page: every video and every judge figure
is on the page (in the reports' layout), the targets' verdicts follow the figures, and bad input
(a missing judge line, a missing video) is one error sentence and exit 1."""

import json
import os
import random
import subprocess
import sys
import tempfile
import unittest
from html.parser import HTMLParser

ROOT = os.environ.get("HIERFACE_SOURCE_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "scripts", "redub-page.py")


class Page(HTMLParser):
    """The page's <video> sources, table cells and ids, read back independently."""

    def __init__(self, text):
        super().__init__()
        self.videos, self.cells, self.ids, self.links = [], [], set(), []
        self._cell = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "video":
            self.videos.append((a.get("src"), "controls" in a))
        if tag in ("td", "th"):
            self._cell = ""
        if tag == "a" and "href" in a:
            self.links.append(a["href"])
        if "id" in a:
            self.ids.add(a["id"])

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.cells.append(self._cell.strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def judge_line(truth, synth, rng):
    return {"truth": truth, "synth": synth, "frames": 75, "r0": round(rng.uniform(-0.2, 0.99), 4),
            "lag": rng.randint(-3, 3), "r_lag": round(rng.uniform(0, 0.99), 4),
            "lmd": round(rng.uniform(0.005, 0.03), 6), "truth_frames": 75, "synth_frames": 75,
            "valid": 75, "eye_px": 60.0}


class Demo:
    """A demo folder: clips, videos, a manifest and judge lines with random figures."""

    def __init__(self, folder, ids, seed):
        rng = random.Random(seed)
        self.folder, self.rows, self.judge = folder, [], []
        os.makedirs(os.path.join(folder, "clips"))
        for sub in ("redub", "cross", "resynth"):
            os.makedirs(os.path.join(folder, sub))
        clips = {i: os.path.join(folder, "clips", i + ".mpg") for i in ids}
        for c in clips.values():
            open(c, "w").close()
        for k, a in enumerate(ids):
            b = ids[(k + 1) % len(ids)]
            self.add("own", f"redub/{a}.mp4", clips[a], clips[a], [clips[a]], rng)
            self.add("cross", f"cross/{a}-on-{b}.mp4", clips[a], clips[b], [clips[a], clips[b]], rng)
            self.add("resynth", f"resynth/{a}.mp4", clips[a], clips[a], [clips[a]], rng)
        self.manifest = os.path.join(folder, "manifest.txt")
        with open(self.manifest, "w") as f:
            f.write("# kind video speech footage\n")
            f.writelines(f"{r[0]} {r[1]} {r[2]} {r[3]}\n" for r in self.rows)
        self.write_judge()

    def add(self, kind, video, speech, footage, truths, rng):
        open(os.path.join(self.folder, video), "wb").close()
        self.rows.append((kind, video, speech, footage))
        for t in truths:
            self.judge.append(judge_line(t, os.path.join(self.folder, video), rng))

    def write_judge(self, drop=None):
        self.judge_path = os.path.join(self.folder, "judge.jsonl")
        with open(self.judge_path, "w") as f:
            for k, j in enumerate(self.judge):
                if k != drop:
                    f.write(json.dumps(j) + "\n")

    def run(self, *extra):
        out = os.path.join(self.folder, "index.html")
        p = subprocess.run([sys.executable, SCRIPT, "--manifest", self.manifest, "--judge", self.judge_path,
                            "-o", out, *extra], capture_output=True, text=True)
        return p, out


class RedubPageTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.demo = Demo(self.tmp.name, ["bgin1s", "brbm8p", "bwag4n"], seed=3)

    def tearDown(self):
        self.tmp.cleanup()

    def test_lists_every_video_and_figure(self):
        p, out = self.demo.run("--eval", "eval/index.html")
        self.assertEqual(p.returncode, 0, p.stderr)
        page = Page(read(out))
        self.assertEqual(sorted(src for src, _ in page.videos), sorted(r[1] for r in self.demo.rows))
        self.assertTrue(all(controls for _, controls in page.videos))
        cells = " | ".join(page.cells)
        for j in self.demo.judge:
            self.assertIn(f"{j['r0']:.3f}", cells, j)
            self.assertIn(f"{j['lmd']:.4f}", cells, j)
            self.assertIn(f"{j['lag']:+d}", cells, j)
        self.assertIn("eval/index.html", page.links)
        # Laid out like the reports (reports/hfreport.py): 1200 px, figures in cells that never wrap.
        text = read(out)
        self.assertIn("max-width: 1200px", text)
        for j in self.demo.judge:
            self.assertIn(f'<td class="num">{j["r0"]:.3f}</td>', text, j)
        # Every table row links to a video's heading.
        for href in page.links:
            if href.startswith("#"):
                self.assertIn(href[1:], page.ids)

    def test_verdicts_follow_the_figures(self):
        j = self.demo.judge
        for line in j:
            line.update(r0=0.9, lmd=0.01, lag=0)
        cross_vs_footage = [k for k, line in enumerate(j) if "-on-" in line["synth"]][1::2]
        for k in cross_vs_footage:
            j[k]["r0"] = 0.2
        self.demo.write_judge()
        p, out = self.demo.run()
        self.assertEqual(p.returncode, 0, p.stderr)
        cells = Page(read(out)).cells
        self.assertNotIn("missed", cells)
        self.assertEqual(cells.count("met"), 1 + 2 * 3)  # the own-clip mean, two per cross re-dub
        # One own clip far out of sync: its mean misses, on r0 alone.
        j[0]["r0"] = -0.9
        self.demo.write_judge()
        p, out = self.demo.run()
        self.assertEqual([c for c in Page(read(out)).cells if c.startswith("missed")], ["missed (r0)"])
        # And far off the mouth's shape too.
        j[4]["lmd"] = 0.2  # the second own clip (four lines per sentence)
        self.demo.write_judge()
        p, out = self.demo.run()
        self.assertEqual([c for c in Page(read(out)).cells if c.startswith("missed")], ["missed (r0, LMD)"])

    def test_timings_table(self):
        t = os.path.join(self.demo.folder, "timings.txt")
        with open(t, "w") as f:
            f.write("build 61.4 110.2\nredub 40.0 70.9\n")
        p, out = self.demo.run("--timings", t)
        self.assertEqual(p.returncode, 0, p.stderr)
        cells = Page(read(out)).cells
        self.assertIn("build", cells)
        self.assertIn("101", cells)  # total wall
        self.assertIn("181", cells)  # total CPU

    def assert_one_error(self, p, words):
        self.assertEqual(p.returncode, 1)
        err = p.stderr.strip()
        self.assertEqual(len(err.splitlines()), 1, err)
        self.assertTrue(err.startswith("redub-page: "), err)
        for w in words:
            self.assertIn(w, err)

    def test_missing_judge_line(self):
        for k in (0, 3):  # an own re-dub's line; a cross re-dub's line against its footage
            self.demo.write_judge(drop=k)
            p, out = self.demo.run()
            missing = self.demo.judge[k]
            self.assert_one_error(p, ["no judge line", os.path.basename(missing["synth"]),
                                      os.path.basename(missing["truth"])])
            self.assertFalse(os.path.exists(out))

    def test_missing_video(self):
        os.unlink(os.path.join(self.demo.folder, "cross", "brbm8p-on-bwag4n.mp4"))
        p, out = self.demo.run()
        self.assert_one_error(p, ["brbm8p-on-bwag4n.mp4", "does not exist", "line 6"])
        self.assertFalse(os.path.exists(out))

    def test_bad_lines(self):
        with open(self.demo.judge_path, "a") as f:
            f.write('{"truth": "x"}\n')
        p, _ = self.demo.run()
        self.assert_one_error(p, ["judge.jsonl line 13", "not a hierface judge line"])
        self.demo.write_judge()
        with open(self.demo.manifest, "a") as f:
            f.write("dubbed redub/bgin1s.mp4\n")
        p, _ = self.demo.run()
        self.assert_one_error(p, ["manifest.txt line 11"])

    def test_old_page_kept_on_error(self):
        p, out = self.demo.run()
        self.assertEqual(p.returncode, 0, p.stderr)
        before = read(out)
        self.demo.write_judge(drop=1)
        p, _ = self.demo.run()
        self.assertEqual(p.returncode, 1)
        self.assertEqual(read(out), before)
        self.assertEqual([f for f in os.listdir(self.demo.folder) if f.endswith(".tmp")], [])


if __name__ == "__main__":
    unittest.main()
