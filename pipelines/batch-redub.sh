#!/bin/sh
# Many re-dubs at once with GNU parallel: one `hierface redub` per line
# "SPEECH BACKGROUND OUTPUT" of PAIRS (blank lines and # comments skipped),
# as many at a time as parallel runs (one per core; -j N to change).
#
# usage: MODEL=speaker.hface pipelines/batch-redub.sh PAIRS [PARALLEL-OPTION ...]
#   e.g. MODEL=m2.hface pipelines/batch-redub.sh pairs.txt -j 2
#        MODEL=m2.hface pipelines/batch-redub.sh pairs.txt --sshlogin 2/:,4/user@render1
# Options after PAIRS go to parallel as they are (--sshlogin, -j, --joblog,
# --resume ...). Remote hosts need hierface, the model and the files at the
# same paths (a shared file system). Each job loads the model: memory is
# about the model file's size per job.
# Environment: MODEL (required), REDUB_OPTS (more hierface redub options,
# e.g. "--fit loop --region face --blink"), HIERFACE (the tool; default
# build/tools/hierface beside this script, else hierface on PATH).
# Exit status: the number of failed jobs (parallel's), 0 when all succeeded;
# each failure is one line on stderr naming the files.
# A Slurm array job doing the same: docs/tutorial.md, "Re-dubbing".
# Twin test: tests/pipelines/redub_lines.cpp (BatchScript).
set -eu
if [ $# -lt 1 ] || [ -z "${MODEL:-}" ]; then
    echo "usage: MODEL=speaker.hface $0 PAIRS [PARALLEL-OPTION ...]" >&2
    exit 2
fi
pairs=$1
shift
if [ ! -r "$pairs" ]; then
    echo "$0: cannot read $pairs" >&2
    exit 2
fi
if ! command -v parallel >/dev/null 2>&1; then
    echo "$0: GNU parallel is missing (install the Debian package parallel)" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
hierface=${HIERFACE:-$here/../build/tools/hierface}
[ -x "$hierface" ] || hierface=hierface
sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$pairs" |
    parallel --will-cite --colsep '[[:space:]]+' --halt never "$@" \
        "$hierface" redub --model "$MODEL" --audio {1} --background {2} -o {3} ${REDUB_OPTS:-}
