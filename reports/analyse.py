"""The report of `hierface analyse`: DIR/analyse.json and DIR/blinks.csv ->
DIR/index.html, DIR/<node>-modes.png (the first modes against time, one
panel per clip) and, for nodes with an eye-open mode, DIR/<node>-blinks.png
(the eye-open trajectory with the blinks found in it) and
DIR/<node>-durations.png (onset and offset durations of every blink)."""

import csv
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import hfreport as hr  # noqa: E402

PANEL_PX = 200  # height of one clip's panel


def panels(n):
    fig, axes = hr.figure(1080, 50 + PANEL_PX * n, nrows=n, sharex=True, squeeze=False)
    return fig, axes[:, 0]


def above(ax, ncol):
    """The legend above the top panel, right of its (left-aligned) title: it hides no data."""
    ax.legend(fontsize=8, ncol=ncol, loc="lower right", bbox_to_anchor=(1, 1), frameon=False, borderaxespad=0.2)


def modes_figure(node, out):
    fig, axes = panels(len(node["clips"]))
    for ax, clip in zip(axes, node["clips"]):
        for label, values in zip(node["modes"], clip["c_sd"]):
            ax.plot(clip["t_s"], hr.nums(values), lw=1.5, label=label)
        ax.set_title("clip " + clip["id"], fontsize=10, loc="left")
        ax.set_ylabel("c / s.d.")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    above(axes[0], len(node["modes"]))
    return hr.image(fig, out, node["name"] + "-modes.png",
                    "modes 0-%d of %s against time, %d clips" % (len(node["modes"]) - 1, node["name"], len(node["clips"])))


def blinks_figure(node, blink_sd, out):
    b = node["blinks"]
    fig, axes = panels(len(b["clips"]))
    for ax, clip in zip(axes, b["clips"]):
        ax.plot(clip["t_s"], hr.nums(clip["eye_open_sd"]), color="#4c72b0", lw=1.5, label="eye-open")
        ax.axhline(b["threshold_sd"], color="#c44e52", ls="--", lw=1, label="mean \u2212 %g s.d." % blink_sd)
        marks = [hr.nums(m) for m in clip["blinks"]]
        for k, (marker, colour, label) in enumerate((("v", "#55a868", "blink start"), ("o", "#c44e52", "closed"),
                                                      ("^", "#dd8452", "blink end"))):
            ax.plot([m[2 * k] for m in marks], [m[2 * k + 1] for m in marks], marker, color=colour, ms=6, label=label)
        ax.set_title("clip %s, %d blink%s" % (clip["id"], len(marks), "" if len(marks) == 1 else "s"), fontsize=10,
                     loc="left")
        ax.set_ylabel("eye-open / s.d.")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    above(axes[0], 5)
    return hr.image(fig, out, node["name"] + "-blinks.png", "eye-open trajectory of %s with its blinks" % node["name"])


def durations_figure(node, rows, out):
    """Histograms of the onset and offset durations of the complete blinks."""
    done = [r for r in rows if r["node"] == node["name"] and r["complete"] == "1"]
    if not done:
        return hr.para("No complete blink: no durations to show.", "note")
    onset = [int(r["onset_frames"]) for r in done]
    offset = [int(r["offset_frames"]) for r in done]
    top = max(onset + offset)
    fig, ax = hr.figure(640, 300)
    bins = [x - 0.5 for x in range(0, top + 2)]
    ax.hist([onset, offset], bins=bins, label=["onset (start to closed)", "offset (closed to end)"],
            color=["#55a868", "#dd8452"])
    ax.set_xlabel("frames")
    ax.set_ylabel("blinks")
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.set_title("%s: durations of %d complete blinks" % (node["name"], len(done)), fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    return hr.image(fig, out, node["name"] + "-durations.png", "blink onset and offset durations of " + node["name"])


def blink_table(nodes, fps):
    rows = []
    for n in nodes:
        b = n["blinks"]
        rows.append([n["name"], "%+d \u00d7 c[%d]" % (b["sign"], b["mode"]), hr.fixed(b["r"], 2), b["detected"],
                     b["complete"], hr.fixed(b["per_minute"], 1), hr.fixed(b["onset_median"], 1),
                     hr.fixed(b["onset_mean"], 2), hr.fixed(b["offset_median"], 1), hr.fixed(b["offset_mean"], 2)])
    return hr.table(["node", "eye-open", "r", "blinks", "complete", "per minute", "onset median", "onset mean",
                     "offset median", "offset mean"], rows, numeric=set(range(2, 10)))


def build(out):
    a = hr.load_json(out, "analyse.json")
    with open(out / "blinks.csv", newline="", encoding="utf-8") as f:
        blink_rows = list(csv.DictReader(f))
    eyes = [n for n in a["nodes"] if "blinks" in n]
    body = [hr.para("Model %s: %d training clips, %d frames at %g fps. Parameters are in units of their standard "
                    "deviation; modes are numbered from 0 as c[k]. Data: analyse.json, blinks.csv (every blink found)."
                    % (a["model"], a["clips"], a["frames"], a["fps"]))]
    if eyes:
        body += [hr.heading("Blinks"),
                 hr.para("A blink is a dip of the eye-open trajectory below its mean \u2212 %g s.d.; it starts and ends "
                         "where the trajectory is back at the clip's median (open) level. Onset = start to closed, "
                         "offset = closed to end, in frames at %g fps over the complete blinks (thesis \u00a710.1: "
                         "onset \u2248 3, offset \u2248 7 frames at 25 fps)." % (a["blink_sd"], a["fps"])),
                 blink_table(eyes, a["fps"])]
    for n in a["nodes"]:
        body += [hr.heading(n["name"]), modes_figure(n, out)]
        if "blinks" in n:
            body += [hr.heading(n["name"] + " blinks", 3), blinks_figure(n, a["blink_sd"], out),
                     durations_figure(n, blink_rows, out)]
    hr.write_page(out, "Appearance parameters over the training clips", body)


if __name__ == "__main__":
    hr.main(build)
