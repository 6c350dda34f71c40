"""The report of `hierface eval`: DIR/summary.json and DIR/trajectories.json
-> DIR/index.html, DIR/scores.png (the main figures per configuration) and
DIR/plots/<sentence>.png (mouth opening and first modes, truth against the
main configurations)."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import hfreport as hr  # noqa: E402

# The columns of the table, in order: summary.json's metric -> header. A
# metric summary.json adds later is shown after these under its own name.
METRICS = [("luminance_rms", "luminance RMS"), ("shape_rms_px", "shape RMS (px)"), ("c_rms", "c RMS"),
           ("bx_rms", "b_x RMS"), ("bl_rms", "b_l RMS"), ("opening_r0", "opening r0"),
           ("opening_abs_lag", "opening |lag| (frames)")]
# The configurations drawn in the per-sentence figures (the others are in the table).
SHOWN = ["default", "hmcm-thesis", "sam", "knn"]
COLOURS = ["#4c72b0", "#dd8452", "#55a868", "#c44e52"]


def metric_columns(configs):
    keys = [m for m, _ in METRICS]
    extra = sorted({m for c in configs.values() for m in c["mean"]} - set(keys))
    return [(m, label) for m, label in METRICS if any(m in c["mean"] for c in configs.values())] + [(m, m) for m in extra]


def mean_sd(c, m):
    """'mean ± s.d.' with three decimals, as summary.json has them."""
    mean, sd = c["mean"].get(m), c["sd"].get(m)
    if mean is None:
        return "\u2013"
    return "%.3f \u00b1 %s" % (mean, "\u2013" if sd is None else "%.3f" % sd)


def counted(a, num, den):
    """'k/n' of an articulation count (bilabial closures and the like), '–' without one."""
    return "\u2013" if not a or a.get(den, 0) == 0 else "%d/%d" % (a[num], a[den])


def score_table(s, metrics):
    header = ["configuration"] + [label for _, label in metrics] + ["silence s.d. ratio", "silence offset (s.d.)"]
    rows = []
    for name in s["order"]:
        c = s["configs"][name]
        sil = c.get("silence", {})
        rows.append([name] + [mean_sd(c, m) for m, _ in metrics] +
                    [hr.fixed(sil.get("sd_ratio"), 2), hr.fixed(sil.get("mean_offset_sd"), 2)])
    return hr.table(header, rows, numeric=set(range(1, len(header))))


def articulation_table(s):
    """Counts over the sentences with a word alignment, or None without any."""
    if not any(s["configs"][n].get("articulation") for n in s["order"]):
        return None
    header = ["configuration", "b/p/m closures reproduced", "false closures at open onsets", "wide openings reached"]
    rows = []
    for name in s["order"]:
        a = s["configs"][name].get("articulation", {})
        rows.append([name, counted(a, "reproduced_closures", "real_closures"),
                     counted(a, "false_closures", "open_onsets"), counted(a, "openings_reached", "wide_openings")])
    return hr.table(header, rows, numeric={1, 2, 3})


def scores_figure(s, out):
    """Opening r0 and c RMS per configuration, mean ± s.d. over sentences."""
    names = s["order"]
    fig, axes = hr.figure(1080, 340, ncols=2)
    for ax, (m, label) in zip(axes, [("opening_r0", "opening r0 (higher is better)"), ("c_rms", "c RMS (lower is better)")]):
        means = [hr.num(s["configs"][n]["mean"].get(m)) for n in names]
        sds = [hr.num(s["configs"][n]["sd"].get(m)) for n in names]
        ax.bar(range(len(names)), means, yerr=sds, capsize=3,
               color=[COLOURS[SHOWN.index(n)] if n in SHOWN else "#999999" for n in names])
        for x, v in enumerate(means):
            if v != v:  # NaN: undefined for this configuration (a constant mouth has no r0)
                ax.text(x, 0.02, "n/a", ha="center", va="bottom", fontsize=8, rotation=90,
                        transform=ax.get_xaxis_transform())
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=30, ha="right")
        ax.set_title(label, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    return hr.image(fig, out, "scores.png", "opening r0 and c RMS per configuration, mean and s.d. over sentences")


def sentence_figure(sentence, out):
    """2 x 2 panels: the mouth opening per scored frame and modes c[0..2]
    over video frames, truth (black) against the shown configurations."""
    configs = [c for n in SHOWN for c in sentence["configs"] if c["name"] == n]
    modes = len(sentence["truth_c"])
    fig, axes = hr.figure(1080, 520, nrows=2, ncols=2, sharex=True)
    axes = axes.ravel()
    if configs:
        first = configs[0]
        axes[0].plot(first["opening_frames"], hr.nums(first["opening_truth_px"]), color="k", lw=2, label="truth")
    for colour, c in zip(COLOURS, configs):
        axes[0].plot(c["opening_frames"], hr.nums(c["opening_synth_px"]), color=colour, lw=1, label=c["name"])
    axes[0].set_title("mouth opening (px)", fontsize=10)
    for k in range(3):
        ax = axes[k + 1]
        ax.set_title("c mode %d" % k, fontsize=10)
        if k >= modes:
            ax.text(0.5, 0.5, "the node has %d modes" % modes, ha="center", transform=ax.transAxes)
            continue
        ax.plot(hr.nums(sentence["truth_c"][k]), color="k", lw=2)
        for colour, c in zip(COLOURS, configs):
            if k < len(c["c"]):
                ax.plot(hr.nums(c["c"][k]), color=colour, lw=1)
    for ax in axes:
        ax.grid(alpha=0.3)
    for ax in axes[2:]:
        ax.set_xlabel("video frame")
    fig.suptitle(sentence["id"], x=0.01, ha="left", fontsize=11)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="upper right", ncol=len(configs) + 1, fontsize=8)
    name = "plots/%s.png" % sentence["id"]
    return hr.image(fig, out, name, "mouth opening and modes 0-2 of %s, truth and %s" %
                    (sentence["id"], ", ".join(c["name"] for c in configs)))


def build(out):
    s = hr.load_json(out, "summary.json")
    t = hr.load_json(out, "trajectories.json")
    s["order"] = [n for n in t["configs"] if n in s["configs"]]  # as evaluated (summary.json's keys are sorted)
    metrics = metric_columns(s["configs"])
    body = [hr.para("%d test sentences, each synthesised from its own speech. RMS per frame averaged over frames "
                    "(mean \u00b1 s.d. over sentences); opening r0 = Pearson r of the synthesised and real inner-lip "
                    "gap; |lag| in video frames. Silence: inner-lip gap over the GRID sil frames (2 in from each "
                    "edge), synthetic s.d. over real s.d. (target \u2264 1.5) and |mean difference| in real s.d. "
                    "(target \u2264 1). Data: summary.json, trajectories.json." % len(s["sentences"])),
            hr.heading("Scores"), score_table(s, metrics),
            hr.para("The lip-sync judge (hierface judge: r0, lag and LMD of a rendered video) is not part of this "
                    "evaluation, which scores trajectories; the demo page judges the rendered re-dubs.", "note"),
            scores_figure(s, out),
            hr.heading("Configurations"),
            hr.table(["configuration", "what it is"], [[n, s["configs"][n]["description"]] for n in s["order"]]),
            hr.heading("Trajectories"),
            hr.para("Truth in black; the configurations " + ", ".join(SHOWN) + " in colour. The opening is drawn "
                    "over the scored frames (frames without a face are left out).", "note")]
    articulation = articulation_table(s)
    if articulation is not None:
        at = body.index(next(b for b in body if b == hr.heading("Configurations")))
        body[at:at] = [hr.heading("Lip closures and openings"),
                       hr.para("At the onsets of words that begin with /b/, /p/ or /m/ (the letter m at its end): the "
                               "real closures the synthetic lips reproduce; at onsets where the real mouth stays open, "
                               "the synthetic closures; and the real mouth's widest openings the synthetic one reaches "
                               "within 80 %. Levels relative to each real clip's own 2nd-98th percentile gap "
                               "(docs/method.md, synthesis evaluation)."),
                       articulation]
    (out / "plots").mkdir(exist_ok=True)
    body += [sentence_figure(sentence, out) for sentence in t["sentences"]]
    hr.write_page(out, "Speech-driven synthesis: evaluation", body)


if __name__ == "__main__":
    hr.main(build)
