"""The report of `hierface select`: DIR/select.csv (one row per model,
energy and k) and DIR/select.json (the run, the chosen k) -> DIR/select.png
(NLL per frame over k, held-out and train, one panel per model) and
DIR/index.html."""

import csv
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import hfreport as hr  # noqa: E402

TITLES = {"hmm": "HMM (HMCM \u03bb_A)", "gmm": "GMM (SAM)"}
XLABEL = {"hmm": "states k", "gmm": "clusters k"}


def read_rows(out):
    path = out / "select.csv"
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        print("%s: cannot read the report's data: %s" % (path, e), file=sys.stderr)
        sys.exit(1)
    for r in rows:
        for key in ("energy", "train_nll", "worst_restart_train_nll", "heldout_nll", "seconds"):
            r[key] = float(r[key])
        for key in ("dims", "k", "restarts"):
            r[key] = int(r[key])
    return rows


def models_of(rows):
    return [m for m in ("hmm", "gmm") if any(r["model"] == m for r in rows)]


def nll_figure(rows, choices, out):
    models = models_of(rows)
    fig, axes = hr.figure(1080, 60 + 380 * len(models), nrows=len(models), squeeze=False)
    colours = hr.pyplot().rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, model in zip(axes[:, 0], models):
        energies = sorted({r["energy"] for r in rows if r["model"] == model})
        for colour, e in zip(colours, energies):
            rs = sorted((r for r in rows if r["model"] == model and r["energy"] == e), key=lambda r: r["k"])
            ks = [r["k"] for r in rs]
            ax.plot(ks, [r["heldout_nll"] for r in rs], "o-", color=colour, lw=2,
                    label="energy %.2f (%d dims), held-out" % (e, rs[0]["dims"]))
            ax.plot(ks, [r["train_nll"] for r in rs], "--", color=colour, lw=1, label="energy %.2f, train" % e)
            held = {r["k"]: r["heldout_nll"] for r in rs}
            for c in choices:
                if c["model"] == model and abs(c["energy"] - e) < 1e-9 and c["plateau_k"] in held:
                    ax.plot([c["plateau_k"]], [held[c["plateau_k"]]], "*", color=colour, ms=14, mec="k")
        ax.set_title("%s: NLL per frame, held-out (solid) and train (dashed); \u2605 plateau k" % TITLES[model],
                     fontsize=10)
        ax.set_xlabel(XLABEL[model])
        ax.set_ylabel("NLL / frame")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=2)
    return hr.image(fig, out, "select.png", "negative log-likelihood per frame over k, per model and energy")


def build(out):
    j = hr.load_json(out, "select.json")
    rows = read_rows(out)
    choices = j["choices"]
    body = [hr.para(j["header"]),
            hr.para("NLL values of different energies have different dimensions (the truncated c): compare k within "
                    "one energy; the HMM's NLL is of whole sequences (with the chain), the GMM's of independent frames. "
                    "Data: select.csv, select.json (select.md has the same tables).", "note"),
            hr.heading("Chosen k"),
            hr.table(["model", "energy", "best k (held-out)", "its NLL / frame", "plateau k (95 % of the fall)"],
                     [[c["model"], hr.fixed(c["energy"], 2), c["best_k"], hr.fixed(c["best_nll"], 4), c["plateau_k"]]
                      for c in choices]),
            nll_figure(rows, choices, out),
            hr.heading("Every fit"),
            hr.table(["model", "energy", "dims", "k", "restarts", "train NLL / frame", "worst restart",
                      "held-out NLL / frame", "seconds"],
                     [[r["model"], hr.fixed(r["energy"], 2), r["dims"], r["k"], r["restarts"], hr.fixed(r["train_nll"], 4),
                       hr.fixed(r["worst_restart_train_nll"], 4), hr.fixed(r["heldout_nll"], 4), hr.fixed(r["seconds"], 1)]
                      for r in rows])]
    hr.write_page(out, "Model selection", body)


if __name__ == "__main__":
    hr.main(build)
