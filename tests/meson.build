# Test environment: isolated GStreamer registry, our plugin first on the
# plugin path (as in gst-plugins-good/tests/check/meson.build, but keeping
# the system plugins: we need filesrc, decodebin, videoconvert...), caches inside the build dir so
# that a read-only ../shared works (CI), and where the corpora live.
test_env = environment()
test_env.set('GST_PLUGIN_PATH_1_0', meson.project_build_root() / 'plugins')
test_env.append('GST_PLUGIN_PATH_1_0', gst_dep.get_variable('pluginsdir'), separator: ':')
# GLib slices would hide leaks from the valgrind tests; harmless elsewhere.
test_env.set('G_SLICE', 'always-malloc')
test_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'test-registry.bin')
test_env.set('GST_PLUGIN_SCANNER_1_0', gst_dep.get_variable('pluginscannerdir', default_value: '/usr/lib/x86_64-linux-gnu/gstreamer1.0/gstreamer-1.0') / 'gst-plugin-scanner')
test_env.set('XDG_CACHE_HOME', meson.current_build_dir() / 'cache')
test_env.set('HIERFACE_SOURCE_ROOT', meson.project_source_root())
test_env.set('HIERFACE_BUILD_ROOT', meson.project_build_root())
test_env.set('HIERFACE_TEST_DATA', meson.current_source_dir() / 'data')
test_env.set('HIERFACE_TOOL', meson.project_build_root() / 'tools' / 'hierface')
test_env.set('CK_DEFAULT_TIMEOUT', '120')

test_common = static_library('hf-test-common', 'common/test_support.cpp', 'common/synthetic_frames.cpp',
  'common/tool_model.cpp', 'common/json_fields.cpp', 'common/synthetic_tracking.cpp',
  dependencies: [hierface_synthetic_dep, gtest_dep, json_dep])
test_common_dep = declare_dependency(link_with: test_common,
  include_directories: include_directories('common'),
  dependencies: [hierface_synthetic_dep, gtest_dep, json_dep])

subdir('lib')
subdir('elements')
subdir('pipelines')
subdir('tools')
subdir('docs')
subdir('scripts')
subdir('web')
