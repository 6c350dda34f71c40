# Benchmarks print figures; they are not tests. Run them from a release
# build pinned to one core: `taskset -c 0 build-release/bench/bench_<name>`.
# bench_track shares the tracker tests' synthetic footage (tests/common/
# synthetic_tracking, built here from source: the tests may be disabled).
# bench_synth (features -> params per method) runs through synth_speed.sh;
# long_speech_memory.sh measures hmcmsynth's peak memory on 1 vs 10 min.
foreach b : ['mfcc', 'pca', 'hmm', 'track', 'dlib', 'track_grid', 'warp', 'compose', 'model', 'recon', 'load', 'synth']
  src = ['bench_' + b + '.cpp']
  incdirs = []
  if b == 'track'
    src += '../tests/common/synthetic_tracking.cpp'
    incdirs = include_directories('../tests/common')
  endif
  # track_grid reads GRID clips through the GStreamer media reader.
  executable('bench_' + b, src, include_directories: incdirs,
    dependencies: [b in ['track_grid', 'model', 'synth'] ? hierface_gst_dep : hierface_dep, hierface_synthetic_dep])
endforeach
# Long test footage from GRID clips and the tracker's misses on it (issue 21,
# bench/long_footage.sh).
executable('make_long_footage', 'make_long_footage.cpp', dependencies: [hierface_gst_dep])
executable('bench_face_count', 'bench_face_count.cpp', dependencies: [hierface_gst_dep, dlib_dep])
