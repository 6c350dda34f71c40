"""Shared code of hierface's HTML reports (reports/<name>.py).

The convention (docs/architecture.md): a `hierface` command writes the data
of its report as JSON into an output folder, then runs
`/usr/bin/python3 reports/<name>.py DIR` (tools/report_runner.cpp), and the
script writes DIR/index.html and its figures DIR/*.png. A report script is

    import hfreport
    def build(out):                      # out: the folder, a pathlib.Path
        data = hfreport.load_json(out, "analysis.json")
        fig, ax = hfreport.figure()      # matplotlib, Agg backend
        ...
        body = [hfreport.heading("..."), hfreport.image(fig, out, "rates.png", "alt text"),
                hfreport.table(["a", "b"], rows)]
        hfreport.write_page(out, "Title", body)
    hfreport.main(build)

Pages fit a 1200 px window (a table wider than the page scrolls inside
it); numbers in tables never wrap (their headers may); figures are saved
at a fixed size and DPI so reports of different runs compare side by side.
When matplotlib cannot be imported the script exits with status 3
(NO_MATPLOTLIB), which the command line turns into one sentence.
"""

import html
import json
import math
import os
import pathlib
import sys
import tempfile

NO_MATPLOTLIB = 3

# Page width the CSS is laid out for; figures are made to fit it.
PAGE_PX = 1200
DPI = 100

CSS = """
body { font-family: system-ui, sans-serif; margin: 0 auto; padding: 12px 16px; max-width: %dpx;
       box-sizing: border-box; color: #222; }
h1 { font-size: 1.5em; margin: 0.4em 0; }
h2 { font-size: 1.2em; margin: 1.2em 0 0.4em; border-bottom: 1px solid #ccc; }
p, li { line-height: 1.4; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.9em; }
th, td { padding: 3px 8px; border-bottom: 1px solid #ddd; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
th.num { text-align: right; }
td.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
.wide { max-width: 100%%; overflow-x: auto; }
td.nowrap { white-space: nowrap; }
img { max-width: 100%%; height: auto; display: block; margin: 0.5em 0; }
.note { color: #666; font-size: 0.9em; }
.figs { display: flex; flex-wrap: wrap; gap: 8px; }
.figs img { max-width: calc(50%% - 4px); }
""" % PAGE_PX

_plt = None


def pyplot():
    """matplotlib.pyplot with the Agg backend (no display needed)."""
    global _plt
    if _plt is None:
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError as e:
            print("hfreport: matplotlib is missing (%s): install python3-matplotlib" % e, file=sys.stderr)
            sys.exit(NO_MATPLOTLIB)
        _plt = plt
    return _plt


def figure(width_px=PAGE_PX * 0.9, height_px=420, nrows=1, ncols=1, **kw):
    """A new figure of the given size in pixels, and its axes (an array of
    them for nrows or ncols > 1; other keywords go to pyplot.subplots)."""
    plt = pyplot()
    return plt.subplots(nrows, ncols, figsize=(width_px / DPI, height_px / DPI), dpi=DPI, **kw)


def num(value):
    """A JSON number for matplotlib: null (a non-finite figure) as NaN, so a
    line breaks there instead of bridging the gap."""
    return float("nan") if value is None else float(value)


def nums(values):
    return [num(v) for v in values]


def save_figure(fig, out, name):
    """Saves `fig` as out/name (PNG) and closes it."""
    fig.tight_layout()
    fig.savefig(pathlib.Path(out) / name, dpi=DPI)
    pyplot().close(fig)


def image(fig, out, name, alt):
    """Saves the figure and returns its <img> element."""
    save_figure(fig, out, name)
    return img(name, alt)


def img(name, alt, link=False):
    """An <img> of out/name (a figure or a picture the command wrote); with
    `link` it opens the file at full size when clicked."""
    tag = '<img src="%s" alt="%s">' % (html.escape(name), html.escape(alt))
    return '<a href="%s">%s</a>' % (html.escape(name), tag) if link else tag


def esc(text):
    return html.escape(str(text))


def heading(text, level=2):
    return "<h%d>%s</h%d>" % (level, esc(text), level)


def para(text, cls=None):
    """A paragraph of plain text (escaped)."""
    return "<p%s>%s</p>" % (' class="%s"' % cls if cls else "", esc(text))


def fmt(value, digits=3, percent=False):
    """A number for a table: None/NaN as an en dash, rates as percentages."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "\u2013"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if percent:
        return "%.1f %%" % (100 * value)
    return "%.*g" % (digits, value) if abs(value) >= 1e-3 or value == 0 else "%.2e" % value


def fixed(value, digits):
    """A number with `digits` decimals (None/NaN as an en dash): for columns
    whose figures are compared with one another or with printed ones."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "\u2013"
    return "%.*f" % (digits, value)


def table(header, rows, numeric=None):
    """An HTML table. `numeric`: column indices right-aligned and never
    wrapped (default: every column whose cells are all numbers or dashes)."""
    def is_num(s):
        s = str(s).replace("%", "").replace("\u2013", "").strip()
        try:
            float(s)
            return True
        except ValueError:
            return s == ""
    if numeric is None:
        numeric = {i for i in range(len(header)) if rows and all(is_num(r[i]) for r in rows)}
    out = ['<div class="wide"><table><tr>']
    for i, h in enumerate(header):
        out.append('<th%s>%s</th>' % (' class="num"' if i in numeric else "", esc(h)))
    out.append("</tr>")
    for r in rows:
        out.append("<tr>" + "".join('<td%s>%s</td>' % (' class="num"' if i in numeric else "", esc(c))
                                    for i, c in enumerate(r)) + "</tr>")
    out.append("</table></div>")
    return "\n".join(out)


def page(title, body, css=""):
    """A whole HTML page: `body` is a list of HTML fragments; `css` rules of
    this page only, after the shared ones."""
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            "<title>%s</title>\n<style>%s%s</style></head>\n<body>\n<h1>%s</h1>\n%s\n</body></html>\n"
            % (esc(title), CSS, css, esc(title), "\n".join(body)))


def write_page(out, title, body, name="index.html", css=""):
    """Writes the page as out/name: beside it first, then renamed, so a
    reader never sees half a page and a failed write leaves the old one."""
    path = pathlib.Path(out) / name
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(page(title, body, css))
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def load_json(out, name):
    path = pathlib.Path(out) / name
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        print("%s: cannot read the report's data: %s" % (path, e), file=sys.stderr)
        sys.exit(1)


def main(build, matplotlib=True):
    """Runs build(DIR) for `script DIR` (exit 2 for a wrong command line).
    A page without figures passes matplotlib=False and works without it."""
    if len(sys.argv) != 2:
        print("usage: %s DIR" % sys.argv[0], file=sys.stderr)
        sys.exit(2)
    out = pathlib.Path(sys.argv[1])
    if matplotlib:
        pyplot()  # fail early, before any output, when matplotlib is missing
    build(out)
