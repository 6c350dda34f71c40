# Benchmarks print figures; they are not tests. Run them from a release
# build pinned to one core: `taskset -c 0 build-release/bench/bench_<name>`.
foreach b : ['mfcc', 'pca', 'track', 'dlib']
  src = 'bench_' + b + '.cpp'
  if fs.exists(src)
    executable('bench_' + b, src, dependencies: [hierface_dep])
  endif
endforeach
