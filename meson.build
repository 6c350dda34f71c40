project('hierface', 'c', 'cpp',
  version: '0.1.0',
  license: 'LGPL-2.1-or-later',
  meson_version: '>= 1.0.0',
  default_options: [
    'cpp_std=c++17',
    'warning_level=2',
    'buildtype=debugoptimized',
    'b_ndebug=if-release',
  ])

cpp = meson.get_compiler('cpp')
fs = import('fs')

# Eigen's matrix products (texture PCA, reconstruction) run 2-4x faster with
# AVX2 + FMA than with the x86-64 baseline (SSE2). Used when the compiler
# accepts the flags and the building machine has the instructions (the build
# is for this machine; -Dsimd=disabled builds a portable baseline binary).
if not get_option('simd').disabled()
  simd_ok = cpp.has_multi_arguments('-mavx2', '-mfma') and cpp.run(
    'int main(void) { __builtin_cpu_init(); return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? 0 : 1; }',
    name: 'CPU has AVX2 and FMA').returncode() == 0
  if simd_ok
    add_project_arguments('-mavx2', '-mfma', language: ['c', 'cpp'])
  elif get_option('simd').enabled()
    error('-Dsimd=enabled, but this compiler or CPU lacks AVX2/FMA')
  endif
endif

# Third-party headers are "system" so their own warnings (Eigen + g++ 12
# -Wmaybe-uninitialized, see docs/platform.md) do not drown ours.
eigen_dep = dependency('eigen3', version: '>= 3.4', include_type: 'system')
# OpenCV: only the modules lib/ uses (core, imgproc), not the whole opencv4
# pkg-config set: on Debian its imgcodecs links GDAL and ~100 libraries more,
# which every process loading libhierface (the plugin, the command line)
# would pay for at start-up. Images are written through libpng (lib/png).
opencv_pc = dependency('opencv4', version: '>= 4.5', include_type: 'system')
opencv_libdir = opencv_pc.get_variable(pkgconfig: 'libdir')
opencv_headers_dep = opencv_pc.partial_dependency(compile_args: true, includes: true)
opencv_dep = declare_dependency(dependencies: [opencv_headers_dep,
  cpp.find_library('opencv_core', dirs: [opencv_libdir]),
  cpp.find_library('opencv_imgproc', dirs: [opencv_libdir])])
# Only for test executables that decode PNGs as an independent check of lib/png.
opencv_imgcodecs_dep = cpp.find_library('opencv_imgcodecs', dirs: [opencv_libdir],
  required: get_option('tests').allowed())
sndfile_dep = dependency('sndfile')
hdf5_dep = dependency('hdf5', language: 'c', include_type: 'system')
dlib_dep = dependency('dlib-1', required: false, include_type: 'system')
if not dlib_dep.found()
  dlib_dep = cpp.find_library('dlib', required: true)
endif
threads_dep = dependency('threads')
# Boost.Math (header-only): the F and binomial distributions of the McGurk
# test's statistics (lib/eval rm_anova, binomial_test).
boost_dep = dependency('boost', version: '>= 1.74', include_type: 'system')

hierface_data_dir = get_option('prefix') / get_option('datadir') / 'hierface'

# The core library. Each lib/<module>/meson.build appends its sources and
# include directory; the library itself is assembled below, with no
# GStreamer or GLib dependency (docs/architecture.md principle 1).
hf_lib_sources = []
hf_lib_incdirs = []
foreach m : ['core', 'stats', 'io', 'audio', 'shape', 'track', 'texture', 'model', 'eval', 'animation',
             'speech2face', 'render']
  subdir('lib' / m)
endforeach

# No hdf5_dep here: lib/io's HDF5 code is the libhierface-hdf5 module below.
hf_lib_deps = [eigen_dep, opencv_dep, sndfile_dep, dlib_dep, threads_dep, json_dep, boost_dep, dependency('dl')]
libhierface = library('hierface', hf_lib_sources,
  include_directories: hf_lib_incdirs,
  dependencies: hf_lib_deps,
  gnu_symbol_visibility: 'default',
  install: true)
hierface_dep = declare_dependency(link_with: libhierface,
  include_directories: hf_lib_incdirs,
  dependencies: [eigen_dep, opencv_dep])

# The model file's HDF5 back-end (lib/io/meson.build): loaded by libhierface
# with dlopen the first time a model is opened, from the folder libhierface.so
# is in, so it is built here (beside it) and installed beside it.
hf_hdf5_module = shared_module('hierface-hdf5', hf_hdf5_backend_sources,
  dependencies: [hierface_dep, hdf5_dep],
  install: true,
  install_dir: get_option('libdir'))

# PNG writing (libpng) for the command line and the synthetic speaker.
subdir('lib/png')

# The synthetic speaker (test and demo data: rendered face + espeak-ng speech)
# is not part of the installed core: its own library, linked by the command
# line, the tests and the benchmarks.
subdir('lib/synthetic')

# Principle 1 (lib/ never includes GStreamer or GLib) is checked on the real
# build by tests/scripts/test_lib_independent.py.

# GStreamer side: shared glue (media reader, caps, frame wrapping) and the plugin.
gst_req = '>= 1.22'
gst_dep = dependency('gstreamer-1.0', version: gst_req)
gstbase_dep = dependency('gstreamer-base-1.0', version: gst_req)
gstvideo_dep = dependency('gstreamer-video-1.0', version: gst_req)
gstaudio_dep = dependency('gstreamer-audio-1.0', version: gst_req)
gstapp_dep = dependency('gstreamer-app-1.0', version: gst_req)
gstcheck_dep = dependency('gstreamer-check-1.0', version: gst_req, required: get_option('tests'))
subdir('plugins')
subdir('tools')

if get_option('tests').allowed()
  gtest_dep = dependency('gtest', main: true, required: get_option('tests'))
  gmock_dep = dependency('gmock', required: false)
  subdir('tests')
endif
subdir('bench')
