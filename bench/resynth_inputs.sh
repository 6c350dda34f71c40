# Sourced by bench/resynth_eval.sh and bench/resynth_tune.sh: reads and
# checks the inputs both take,
#   resynth_inputs SCRIPT SPLIT HELP_LINES "$@"
# with "$@" the script's own BUILD_DIR MODEL GRID_DIR LANDMARK_DIR WORK_DIR
# [...]. Sets build, model, grid, lmdir, work and tool (the hierface
# binary); prints the script's header (lines HELP_LINES of $0) when
# arguments are missing, or one sentence naming what is missing. SPLIT is
# the split file the script reads (test.txt, train.txt). The caller then
# shifts 5 to keep its resynth options.
resynth_inputs() {
    name=$1 split=$2 help=$3
    shift 3
    [ $# -ge 5 ] || { sed -n "${help}p" "$0" >&2; exit 2; }
    build=$1 model=$2 grid=$3 lmdir=$4 work=$5
    tool=$build/tools/hierface
    [ -x "$tool" ] || { echo "$name: $tool is not built." >&2; exit 1; }
    [ -f "$model" ] || { echo "$name: no model $model." >&2; exit 1; }
    [ -f "$grid/splits/$split" ] || { echo "$name: $grid/splits/$split not found." >&2; exit 1; }
    [ -d "$lmdir" ] || { echo "$name: no landmark folder $lmdir." >&2; exit 1; }
}
