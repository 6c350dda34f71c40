"""lib/ never depends on GStreamer or GLib (docs/architecture.md, principle 1).

Checks the real build rather than a list written in meson.build:
1. no compile command of a core library object (libhierface, the HDF5 module,
   the PNG and synthetic-speaker libraries) has a GStreamer or GLib include path;
2. one translation unit that includes every public lib header compiles with the
   core library's own compile command (so a header that includes <gst/...> or
   <glib.h> fails: those folders are not on its include path);
3. libhierface.so links no libgst*/libglib*/libgobject*.
Run from meson (HIERFACE_SOURCE_ROOT, HIERFACE_BUILD_ROOT set).
"""
import json
import os
import pathlib
import shlex
import subprocess
import sys
import tempfile

SOURCE = pathlib.Path(os.environ["HIERFACE_SOURCE_ROOT"])
BUILD = pathlib.Path(os.environ["HIERFACE_BUILD_ROOT"])
CORE_OUTPUTS = ("libhierface.so.p/", "libhierface-hdf5.so.p/", "libhierface-png.a.p/",
                "libhierface-synthetic.a.p/")
FORBIDDEN_INCLUDES = ("gstreamer-1.0", "glib-2.0", "gobject")
FORBIDDEN_LIBS = ("libgst", "libglib", "libgobject", "libgio")

failures = []

commands = json.loads((BUILD / "compile_commands.json").read_text())
core = [c for c in commands if any(o in c.get("output", "") for o in CORE_OUTPUTS)]
if not core:
    sys.exit("no compile command of the core library in compile_commands.json: is this the build root?")
for c in core:
    for arg in shlex.split(c["command"]):
        if any(f in arg for f in FORBIDDEN_INCLUDES):
            failures.append(f"{c['output']} is compiled with {arg}")
            break

headers = sorted(p for p in (SOURCE / "lib").glob("*/include/**/*.hpp"))
if len(headers) < 50:
    sys.exit(f"only {len(headers)} lib headers found under {SOURCE / 'lib'}: wrong source root?")
# The compile command of one synthetic-speaker object (its include path holds
# every lib module's headers, lib/png's and its own), with its source and
# output replaced by a file that includes every header.
lib_cpp = next(c for c in core if "libhierface-synthetic.a.p/" in c["output"] and c["file"].endswith(".cpp"))
args = shlex.split(lib_cpp["command"])
with tempfile.TemporaryDirectory() as tmp:
    tu = pathlib.Path(tmp) / "all_lib_headers.cpp"
    tu.write_text("".join(f'#include "{h}"\n' for h in headers))
    # the object's own source, output and dependency-file options go
    cleaned, skip = [], False
    for a in args:
        if skip:
            skip = False
        elif a in ("-o", "-MQ", "-MF"):
            skip = True
        elif a not in ("-MD", "-c", lib_cpp["file"]):
            cleaned.append(a)
    result = subprocess.run(cleaned + ["-fsyntax-only", str(tu)], cwd=lib_cpp["directory"],
                            capture_output=True, text=True)
    if result.returncode != 0:
        failures.append("the lib headers do not compile without GStreamer/GLib include paths:\n" +
                        result.stderr[-3000:])

so = BUILD / "libhierface.so"
ldd = subprocess.run(["ldd", str(so)], capture_output=True, text=True).stdout
for line in ldd.splitlines():
    name = line.strip().split(" ")[0]
    if name.startswith(FORBIDDEN_LIBS):
        failures.append(f"{so.name} links {name}")

print(f"checked {len(core)} core compile commands, {len(headers)} lib headers, {so.name}'s libraries")
if failures:
    print("\n".join(failures))
    sys.exit(1)
