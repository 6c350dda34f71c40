# Benchmarks print figures; they are not tests. Run them from a release
# build pinned to one core: `taskset -c 0 build-release/bench/bench_<name>`.
foreach b : ['mfcc', 'pca', 'hmm', 'track', 'dlib', 'track_grid', 'warp', 'compose', 'model', 'recon']
  src = 'bench_' + b + '.cpp'
  # track_grid reads GRID clips through the GStreamer media reader.
  executable('bench_' + b, src,
    dependencies: [b in ['track_grid', 'model'] ? hierface_gst_dep : hierface_dep, hierface_synthetic_dep])
endforeach
