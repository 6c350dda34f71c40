# Benchmarks print figures; they are not tests. Run them from a release
# build pinned to one core: `taskset -c 0 build-release/bench/bench_<name>`.
foreach b : ['mfcc', 'pca', 'track', 'dlib', 'track_grid', 'warp']
  src = 'bench_' + b + '.cpp'
  if fs.exists(src)
    # track_grid reads GRID clips through the GStreamer media reader.
    executable('bench_' + b, src, dependencies: [b == 'track_grid' ? hierface_gst_dep : hierface_dep])
  endif
endforeach
