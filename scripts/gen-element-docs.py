#!/usr/bin/python3
"""Writes docs/element-reference.md from what gst-inspect-1.0 reports about
the elements of the hierface plugin, or checks that the committed file is
up to date.

  /usr/bin/python3 scripts/gen-element-docs.py --build-root build          # rewrite the file
  /usr/bin/python3 scripts/gen-element-docs.py --build-root build --check  # diff, exit 1 when stale

The element list comes from `gst-inspect-1.0 hierface`, so a new element
appears without editing this script. For each element the reference gives
the factory details (long name, klass, rank, description), the class
hierarchy, the pad templates with their caps and pad properties, and every
property (type, default, range or enum values, flags, description) except
GstObject's `name` and `parent`.

The output depends only on the plugin: gst-inspect runs with its own empty
registry, the C.UTF-8 locale (untranslated headings, UTF-8 blurbs) and no
colours, and the plugin's file name and version are left out. The script
refuses to write a reference that mentions the build directory.
"""

import argparse
import difflib
import json
import os
import re
import subprocess
import sys
import tempfile

PLUGIN = "hierface"
HEADER = """# Element reference (generated)

<!-- Generated from gst-inspect-1.0 by scripts/gen-element-docs.py. Do not edit by hand:
     /usr/bin/python3 scripts/gen-element-docs.py --build-root build
     rewrites it, and `meson test -C build --suite docs` fails while it is stale. -->

What each element of the `{plugin}` plugin declares: pad templates, caps and properties as
`gst-inspect-1.0` reports them. How the elements behave, with launch lines: [elements.md](elements.md).
Properties inherited from GStreamer base classes (GstBaseSrc's `num-buffers`, GstAggregator's
`latency`, …) are listed with the element's own; GstObject's `name` and `parent` are left out.
"""

# Largest values of the integer types, printed by name in ranges.
NAMED_LIMITS = {
    "2147483647": "INT_MAX",
    "-2147483648": "INT_MIN",
    "4294967295": "UINT_MAX",
    "9223372036854775807": "INT64_MAX",
    "-9223372036854775808": "INT64_MIN",
    "18446744073709551615": "UINT64_MAX",
}
SKIPPED_PROPERTIES = {"name", "parent"}


class Failure(Exception):
    pass


def run_inspect(args, env):
    proc = subprocess.run(["gst-inspect-1.0", "--no-colors", *args], env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise Failure("gst-inspect-1.0 %s failed (exit %d): %s" % (" ".join(args), proc.returncode, proc.stderr.strip()))
    return proc.stdout


def inspect_env(plugin_dir, registry):
    env = dict(os.environ)
    for var in ("GST_PLUGIN_PATH", "LANGUAGE", "LC_MESSAGES"):
        env.pop(var, None)
    env["GST_PLUGIN_PATH_1_0"] = plugin_dir
    env["GST_REGISTRY_1_0"] = registry
    env["GST_INSPECT_NO_COLORS"] = "1"
    env["LC_ALL"] = "C.UTF-8"
    return env


def plugin_elements(text):
    """Element names listed by `gst-inspect-1.0 PLUGIN`, in its order."""
    names = []
    for line in text.splitlines():
        m = re.match(r"^  ([a-z0-9_-]+): \S", line)
        if m:
            names.append(m.group(1))
    return names


def sections(text):
    """Top-level blocks of an element's gst-inspect text: heading -> lines."""
    out, current = {}, None
    for line in text.splitlines():
        if line and not line[0].isspace():
            current = line.rstrip(":").strip()
            out.setdefault(current, [])
        elif current is not None:
            out[current].append(line)
    return out


def key_values(lines):
    out = {}
    for line in lines:
        m = re.match(r"^  (\S.*?)\s{2,}(.*\S)\s*$", line)
        if m:
            out[m.group(1)] = m.group(2)
    return out


def indent(line):
    return len(line) - len(line.lstrip(" "))


def parse_properties(lines):
    """Property entries (name, blurb, detail lines) of a property block."""
    props, base = [], None
    for line in lines:
        if not line.strip():
            continue
        m = re.match(r"^(\s*)([a-z0-9][a-z0-9-]*)\s*: (.*)$", line)
        if m and (base is None or len(m.group(1)) == base):
            base = len(m.group(1))
            props.append({"name": m.group(2), "blurb": m.group(3).strip(), "details": []})
        elif props:
            props[-1]["details"].append(line.strip())
    return [describe_property(p) for p in props]


def limit(value):
    value = value.strip()
    return NAMED_LIMITS.get(value, value)


def describe_property(p):
    flags = ""
    type_line = ""
    enum_values = []
    for d in p["details"]:
        if d.startswith("flags:"):
            flags = d[len("flags:"):].strip()
        elif re.match(r"^\(-?\d+\): ", d) or re.match(r"^\(0x[0-9a-f]+\): ", d):
            m = re.match(r"^\((\S+)\): (\S+)\s+- (.*)$", d)
            if m:
                enum_values.append((m.group(1), m.group(2), m.group(3).strip()))
        elif not type_line:
            type_line = d
    kind, default, rng = type_line, "", ""
    m = re.match(r'^(Enum|Flags) "(\S+)" Default: (.*)$', type_line)
    if m:
        kind = "enum" if m.group(1) == "Enum" else "flags"
        kind += " " + m.group(2)
        nick = re.search(r'"([^"]*)"\s*$', m.group(3))
        default = nick.group(1) if nick else m.group(3).strip()
    else:
        m = re.match(r"^(.*?)\.\s+(?:Range:\s*(.*?)\s+-\s+(.*?)\s+)?Default:\s*(.*?)\s*$", type_line)
        if m:
            kind = m.group(1)
            if m.group(2) is not None:
                rng = "%s – %s" % (limit(m.group(2)), limit(m.group(3)))
            default = limit(m.group(4))
    return {
        "name": p["name"],
        "blurb": p["blurb"],
        "type": kind.strip(),
        "default": default,
        "range": rng,
        "values": enum_values,
        "flags": flags,
    }


def parse_caps(lines):
    """Caps block lines -> list of caps structure strings."""
    structs = []
    for line in lines:
        s = line.strip()
        if not s:
            continue
        m = re.match(r"^([\w-]+): (.*)$", s)
        if m and structs:
            value = re.sub(r"\((?:string)\)", "", m.group(2)).strip()
            structs[-1][1].append("%s=%s" % (m.group(1), value))
        else:
            structs.append((s, []))
    return [", ".join([name] + fields) for name, fields in structs]


def parse_pad_templates(lines):
    pads, mode = [], None
    for line in lines:
        s = line.strip()
        m = re.match(r"^(SRC|SINK) template: '([^']+)'$", s)
        if m:
            pads.append({"direction": m.group(1).lower(), "name": m.group(2), "availability": "",
                         "caps": [], "type": "", "props": []})
            mode = None
            continue
        if not pads or not s:
            continue
        pad = pads[-1]
        if s.startswith("Availability:"):
            pad["availability"] = s.split(":", 1)[1].strip().lower()
        elif s == "Capabilities:":
            mode = "caps"
        elif s.startswith("Type:"):
            pad["type"] = s.split(":", 1)[1].strip()
            mode = None
        elif s == "Pad Properties:":
            mode = "props"
        elif mode == "caps":
            pad["caps"].append(line)
        elif mode == "props":
            pad["props"].append(line)
    for pad in pads:
        pad["caps"] = parse_caps(pad["caps"])
        pad["props"] = parse_properties(pad["props"])
    return pads


def hierarchy(lines):
    names = [m.group(1) for m in (re.search(r"\+----(\S+)", l) for l in lines) if m]
    if "GstElement" in names:
        names = names[names.index("GstElement"):]
    return names


def cell(text):
    return text.replace("|", "\\|").replace("\n", " ")


def access(flags):
    """'rw', 'r' or 'w' plus when it may change (gst-inspect's flags line)."""
    rw = ("r" if "readable" in flags else "") + ("w" if "writable" in flags else "")
    notes = []
    if "changeable only in NULL or READY state" in flags:
        notes.append("NULL/READY only")
    elif "changeable in NULL, READY, PAUSED or PLAYING state" in flags:
        notes.append("any state")
    for word in ("controllable", "deprecated", "conditionally available"):
        if word in flags:
            notes.append(word)
    return ", ".join([x for x in [rw] + notes if x])


def property_table(props):
    rows = ["| property | type | default | range / values | access | description |",
            "|---|---|---|---|---|---|"]
    for p in props:
        if p["name"] in SKIPPED_PROPERTIES:
            continue
        values = p["range"]
        if p["values"]:
            values = "; ".join("`%s` (%s): %s" % (nick, num, desc) for num, nick, desc in p["values"])
        default = "`%s`" % p["default"] if p["default"] not in ("", "null") else ("–" if p["default"] == "null" else "")
        rows.append("| `%s` | %s | %s | %s | %s | %s |" % (
            p["name"], cell(p["type"]), cell(default), cell(values), cell(access(p["flags"])), cell(p["blurb"])))
    return rows


def element_section(name, text):
    sec = sections(text)
    details = key_values(sec.get("Factory Details", []))
    out = ["## `%s`" % name, ""]
    out.append("| | |")
    out.append("|---|---|")
    for key in ("Long-name", "Klass", "Description", "Rank"):
        if key in details:
            out.append("| %s | %s |" % (key.lower().replace("-", " "), cell(details[key])))
    chain = hierarchy(sec.get("GObject", []))
    if chain:
        out.append("| class | %s |" % " → ".join(chain))
    interfaces = [l.strip() for l in sec.get("Implemented Interfaces", []) if l.strip()]
    if interfaces:
        out.append("| interfaces | %s |" % ", ".join(interfaces))
    out.append("")
    pads = parse_pad_templates(sec.get("Pad Templates", []))
    if pads:
        out.append("Pad templates:")
        out.append("")
        out.append("| pad | direction | availability | caps |")
        out.append("|---|---|---|---|")
        for pad in pads:
            caps = "<br>".join("`%s`" % cell(c) for c in pad["caps"]) or "–"
            out.append("| `%s` | %s | %s | %s |" % (pad["name"], pad["direction"], pad["availability"], caps))
        out.append("")
        for pad in pads:
            if pad["props"]:
                out.append("Pad `%s` (%s) properties:" % (pad["name"], pad["type"] or "GstPad"))
                out.append("")
                out.extend(property_table(pad["props"]))
                out.append("")
    props = parse_properties(sec.get("Element Properties", []))
    out.append("Properties:")
    out.append("")
    out.extend(property_table(props))
    out.append("")
    return out


def generate(plugin_dir):
    with tempfile.TemporaryDirectory(prefix="hf-element-docs-") as tmp:
        env = inspect_env(plugin_dir, os.path.join(tmp, "registry.bin"))
        plugin_text = run_inspect([PLUGIN], env)
        names = plugin_elements(plugin_text)
        if not names:
            raise Failure("gst-inspect-1.0 lists no elements in plugin %s under %s." % (PLUGIN, plugin_dir))
        plugin = key_values(sections(plugin_text).get("Plugin Details", []))
        lines = HEADER.format(plugin=PLUGIN).splitlines()
        lines.append("")
        lines.append("Plugin `%s`: %s. Licence %s." % (PLUGIN, plugin.get("Description", ""), plugin.get("License", "?")))
        lines.append("Elements: " + " · ".join("[`%s`](#%s)" % (n, n) for n in names) + ".")
        lines.append("")
        for name in names:
            lines.extend(element_section(name, run_inspect([name], env)))
    text = "\n".join(lines).rstrip("\n") + "\n"
    for marker in {os.path.abspath(plugin_dir), os.path.realpath(plugin_dir)}:
        if marker in text:
            raise Failure("the generated reference mentions the build directory %s; it must not." % marker)
    return names, text


def disabled_options(build_root):
    path = os.path.join(build_root, "meson-info", "intro-buildoptions.json")
    try:
        with open(path, encoding="utf-8") as f:
            return {o["name"] for o in json.load(f) if o.get("value") == "disabled"}
    except (OSError, ValueError, KeyError):
        return set()


def documented_elements(text):
    return re.findall(r"^## `([^`]+)`$", text, flags=re.M)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build-root", required=True, help="meson build folder (holds plugins/)")
    ap.add_argument("--file", default=os.path.join(here, "..", "docs", "element-reference.md"),
                    help="reference to write or check (default: docs/element-reference.md)")
    ap.add_argument("--check", action="store_true", help="compare instead of writing; exit 1 with a diff when stale")
    args = ap.parse_args()
    plugin_dir = os.path.join(args.build_root, "plugins")
    try:
        names, text = generate(plugin_dir)
    except Failure as e:
        print("gen-element-docs: %s" % e, file=sys.stderr)
        return 2
    if not args.check:
        with open(args.file, "w", encoding="utf-8") as f:
            f.write(text)
        print("gen-element-docs: wrote %s (%d elements)" % (os.path.relpath(args.file), len(names)))
        return 0

    try:
        with open(args.file, encoding="utf-8") as f:
            committed = f.read()
    except OSError as e:
        print("gen-element-docs: cannot read %s: %s" % (args.file, e), file=sys.stderr)
        return 1
    # A build with an element's feature option disabled cannot regenerate its section.
    missing = [n for n in documented_elements(committed) if n not in names]
    off = disabled_options(args.build_root)
    if missing and all(n in off for n in missing):
        print("gen-element-docs: skipped: this build disables %s" % ", ".join(missing))
        return 77
    # Regenerated into a temporary file and read back, so the comparison is
    # exactly what writing the file would produce.
    with tempfile.NamedTemporaryFile("w+", encoding="utf-8", suffix=".md") as tmp:
        tmp.write(text)
        tmp.flush()
        tmp.seek(0)
        fresh = tmp.read()
    if fresh == committed:
        print("gen-element-docs: %s is up to date (%d elements)" % (os.path.relpath(args.file), len(names)))
        return 0
    diff = difflib.unified_diff(committed.splitlines(True), fresh.splitlines(True),
                                "committed/" + os.path.basename(args.file), "regenerated/" + os.path.basename(args.file))
    sys.stdout.writelines(diff)
    print("\ngen-element-docs: %s is stale; regenerate it with\n  /usr/bin/python3 scripts/gen-element-docs.py "
          "--build-root %s" % (os.path.relpath(args.file), args.build_root))
    return 1


if __name__ == "__main__":
    sys.exit(main())
