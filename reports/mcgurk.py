"""The McGurk test report (hierface mcgurk analyse): DIR/analysis.json ->
DIR/index.html and the figures of the thesis's Figures 12.2-12.7 (McGurk
rates of real and synthetic clips per size, per tuple and per participant,
for both coding schemes), plus the Turing block's detection rates."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import hfreport as hr  # noqa: E402

SCHEMES = [("any", "any audio \u2013 any McGurk"), ("expected", "expected audio \u2013 expected McGurk \u2013 other")]
COLOURS = {"real": "#4c72b0", "synthetic": "#dd8452"}


def rate_or_zero(r):
    return 0.0 if r is None else r


def bars(ax, groups, series, values, colours, ylabel="McGurk rate"):
    """Grouped bars: values[s][g] for series s over groups g (None = no clips)."""
    n = len(series)
    width = 0.8 / max(n, 1)
    for s, name in enumerate(series):
        xs = [g + (s - (n - 1) / 2) * width for g in range(len(groups))]
        ys = [rate_or_zero(v) for v in values[s]]
        ax.bar(xs, ys, width * 0.95, label=name, color=colours[s])
        for x, v in zip(xs, values[s]):
            if v is None:
                ax.text(x, 0.02, "n/a", ha="center", fontsize=7, rotation=90)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(groups, rotation=30 if len(groups) > 8 else 0, ha="right" if len(groups) > 8 else "center")
    ax.set_ylim(0, 1)
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)


def shades(colour, n):
    import matplotlib.colors as mc
    base = mc.to_rgb(colour)
    return [tuple(1 - (1 - c) * (0.45 + 0.55 * (k + 1) / n) for c in base) for k in range(n)]


def by_size(a, scheme, title, out):
    fig, ax = hr.figure(700, 380)
    vals = []
    for t in ("real", "synthetic"):
        cell = {c["size"]: c[scheme]["rate"] for c in a["cells"] if c["type"] == t}
        vals.append([cell.get(s) for s in a["sizes"]])
    bars(ax, a["sizes"], ["real", "synthetic"], vals, [COLOURS["real"], COLOURS["synthetic"]])
    ax.set_xlabel("clip size (pixels)")
    ax.set_title("McGurk rate by size, " + title, fontsize=10)
    return hr.image(fig, out, "by_size_%s.png" % scheme, "McGurk rate of real and synthetic clips per size, " + title)


def by_tuple(a, scheme, title, out):
    tuples = [t["id"] for t in a["tuple_words"]]
    series, vals, colours = [], [], []
    for t in ("real", "synthetic"):
        for s, col in zip(a["sizes"], shades(COLOURS[t], len(a["sizes"]))):
            rows = {r["tuple"]: r[scheme]["rate"] for r in a["tuples"] if r["type"] == t and r["size"] == s}
            series.append("%s %s" % (t, s))
            vals.append([rows.get(x) for x in tuples])
            colours.append(col)
    fig, ax = hr.figure(1080, 420)
    bars(ax, tuples, series, vals, colours)
    ax.set_title("McGurk rate per tuple, " + title, fontsize=10)
    return hr.image(fig, out, "by_tuple_%s.png" % scheme, "McGurk rate per tuple, type and size, " + title)


def by_participant(a, scheme, title, out):
    people = [p["participant"] for p in a["participants"]]
    vals = [[p[t][scheme]["rate"] for p in a["participants"]] for t in ("real", "synthetic")]
    fig, ax = hr.figure(max(600, min(1080, 60 * len(people) + 200)), 380)
    bars(ax, people, ["real", "synthetic"], vals, [COLOURS["real"], COLOURS["synthetic"]])
    ax.set_title("McGurk rate per participant, " + title, fontsize=10)
    return hr.image(fig, out, "by_participant_%s.png" % scheme, "McGurk rate per participant, " + title)


def anova_table(r):
    if not r["computed"]:
        return hr.para("Not computed: fewer than two participants with an answer in every cell.", "note")
    rows = []
    for key, label in (("type", "type (real, synthetic)"), ("size", "size"), ("interaction", "type \u00d7 size")):
        e = r[key]
        rows.append([label, hr.fmt(e["df"]), hr.fmt(e["df_error"]), hr.fmt(e["f"], 4), hr.fmt(e["p"], 3),
                     hr.fmt(e["partial_eta2"], 3), hr.fmt(e["epsilon_gg"], 3)])
    note = "%d participants" % r["subjects"]
    if r["excluded"]:
        note += "; left out (a cell without an answered clip): " + ", ".join(r["excluded"])
    return hr.table(["effect", "df", "df error", "F", "p", "partial \u03b7\u00b2", "GG \u03b5"], rows) + hr.para(note, "note")


def build(out):
    a = hr.load_json(out, "analysis.json")
    body = [hr.para("%d participants, tuple table %s, %d McGurk clips skipped. Rates are McGurk answers over "
                    "answered clips (docs/mcgurk.md). Data: analysis.json, tuples.csv, participants.csv."
                    % (a["participant_count"], a["tuple_table"], a["skipped"]))]
    rows = [[c["type"], c["size"], c["any"]["clips"], c["any"]["answered"], hr.fmt(c["any"]["rate"], percent=True),
             hr.fmt(c["expected"]["rate"], percent=True)] for c in a["cells"]]
    body += [hr.heading("McGurk rates by video type and size"),
             hr.table(["type", "size", "clips", "answered", "rate (any)", "rate (expected)"], rows)]
    for scheme, title in SCHEMES:
        body += [hr.heading("Scheme: " + title), '<div class="figs">', by_size(a, scheme, title, out),
                 by_participant(a, scheme, title, out), "</div>", by_tuple(a, scheme, title, out),
                 hr.heading("Repeated-measures ANOVA (type \u00d7 size), " + scheme + " scheme", 3),
                 anova_table(a["anova"][scheme])]
    rows = [[p["participant"], hr.fmt(p["real"]["any"]["rate"], percent=True),
             hr.fmt(p["synthetic"]["any"]["rate"], percent=True), hr.fmt(p["real"]["expected"]["rate"], percent=True),
             hr.fmt(p["synthetic"]["expected"]["rate"], percent=True), p["replays"], p["missing"],
             hr.fmt(p["order_matches"]), p["closing"]["computer_generated"] or "\u2013"] for p in a["participants"]]
    body += [hr.heading("Participants"),
             hr.table(["participant", "real (any)", "synthetic (any)", "real (expected)", "synthetic (expected)",
                       "replays", "missing", "order as seeded", "noticed CG?"], rows)]
    notes = [[p["participant"], p["closing"]["noticed"], p["closing"]["computer_generated_which"]]
             for p in a["participants"] if p["closing"]["noticed"] or p["closing"]["computer_generated_which"]]
    if notes:
        body += [hr.heading("Closing answers", 3), hr.table(["participant", "noticed", "which were CG"], notes)]
    if a["unlisted"]:
        body += [hr.heading("Answers no spelling list holds"),
                 hr.para("Review these and add them to the tuple table where they belong.", "note"),
                 hr.table(["tuple", "answer", "count"], [[u["tuple"], u["answer"], u["count"]] for u in a["unlisted"]])]
    if a["turing"]:
        rows = [[t["size"], t["answered"], t["correct"], hr.fmt(t["rate"], percent=True), hr.fmt(t["p_two_sided"]),
                 hr.fmt(t["p_greater"]), "%d / %d" % (t["synth_called_computer"], t["synth_answered"]),
                 "%d / %d" % (t["real_called_computer"], t["real_answered"]), hr.fmt(t["mean_confidence"])]
                for t in a["turing"]]
        fig, ax = hr.figure(600, 340)
        bars(ax, [t["size"] for t in a["turing"]], ["detection rate"], [[t["rate"] for t in a["turing"]]],
             ["#55a868"], ylabel="correct real / computer calls")
        ax.axhline(0.5, color="k", lw=1, ls="--")
        body += [hr.heading("Turing block"), hr.image(fig, out, "turing.png", "Turing block detection rates"),
                 hr.table(["size", "answered", "correct", "rate", "p (two-sided)", "p (better than chance)",
                           "synthetic called CG", "real called CG", "mean confidence"], rows)]
    hr.write_page(out, "McGurk test report", body)


if __name__ == "__main__":
    hr.main(build)
