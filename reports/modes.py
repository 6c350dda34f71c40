"""The page of `hierface modes`: DIR/modes.json -> DIR/index.html. The mode
grids DIR/<node>.png are pictures the command renders (lib/render), not
plots: this page only lists the nodes with their modes, variances and
meanings beside them. Needs no matplotlib."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import hfreport as hr  # noqa: E402


def step_text(s):
    return "mean" if s == 0 else "%+g s.d." % s


def meaning_text(m):
    return "%s, sign %+d (r = %.2f)" % (m["feature"], m["sign"], m["r"])


def node_section(n):
    out = ['<h2 id="%s">%s</h2>' % (hr.esc(n["name"]), hr.esc(n["name"]))]
    what = ("child of %s" % n["parent"] if n["parent"] else "root") + "; %d points, %d texture pixels in a %d\u00d7%d " \
        "frame" % (n["points"], n["pixels"], n["frame"][0], n["frame"][1])
    if not n["animated"]:
        what += ", animated through its children"
    if not n["shown"]:
        return out + [hr.para(what + ". No appearance modes.")]
    out.append(hr.para(what + ". Appearance: %d modes (%d shape + %d grey parameters), %.1f %% of the variance kept."
                       % (n["modes"], n["shape_modes"], n["grey_modes"], 100 * n["kept_energy"])))
    rows, cum = [], 0.0
    for s in n["shown"]:
        cum += s["variance_share"]
        meanings = "; ".join(meaning_text(m) for m in n["meanings"] if m["mode"] == s["mode"]) or "\u2013"
        rows.append([s["mode"], "%.4g" % s["sd"], hr.fmt(s["variance_share"], percent=True), hr.fmt(cum, percent=True),
                     meanings])
    out.append(hr.table(["mode", "s.d.", "variance", "cumulative", "meaning"], rows, numeric={0, 1, 2, 3}))
    beyond = [m for m in n["meanings"] if m["mode"] >= len(n["shown"])]
    out += [hr.para("%s = mode %d, sign %+d (r = %.2f), beyond the modes shown" % (m["feature"], m["mode"], m["sign"], m["r"]))
            for m in beyond]
    out.append(hr.img(n["png"], "modes 0-%d of %s" % (len(n["shown"]) - 1, n["name"]), link=True))
    return out


def build(out):
    a = hr.load_json(out, "modes.json")
    body = [hr.para("Model %s: layout %s, %d training clips, %d frames at %g fps. Each row of a picture is one mode "
                    "c[k], each column c[k] = s \u00b7 s.d. for s = %s; cells are warped to the synthesised shape, on "
                    "grey, upscaled \u00d7%d (click a picture for its full size). A meaning's sign (+) means that "
                    "increasing c[k] increases the feature. Data: modes.json."
                    % (a["model"], a["layout"], a["clips"], a["frames"], a["fps"],
                       ", ".join(step_text(s) for s in a["steps"]), a["scale"])),
            "<p>Nodes: " + " \u00b7 ".join('<a href="#%s">%s</a>' % (hr.esc(n["name"]), hr.esc(n["name"]))
                                             for n in a["nodes"]) + "</p>"]
    for n in a["nodes"]:
        body += node_section(n)
    hr.write_page(out, "Appearance modes", body)


if __name__ == "__main__":
    hr.main(build, matplotlib=False)
