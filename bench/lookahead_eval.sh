#!/bin/sh
# Fixed-lag vs offline decoding (issue 19) on the synthetic speaker of
# tests/lib/test_streaming_decoder.cpp: for each method and a lookahead of
# 60/100/150/300 ms, the correlation and RMS difference of the fixed-lag
# trajectory to the offline one, and both trajectories' correlation to the
# source's true mouth. Usage: bench/lookahead_eval.sh [BUILD_DIR]
set -eu
build=${1:-build}
"$build/tests/lib/test_streaming_decoder" --gtest_filter=FixedLagDecoder.CloseToOfflineAt150Ms |
    grep -E ' ms: r\(offline\)'
