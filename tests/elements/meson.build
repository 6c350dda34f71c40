# One GstHarness + GoogleTest executable per element: tests/elements/<element>.cpp
# (stream_caps: the params and features stream formats of plugins/common).
# The tests that make their model with build/tools/hierface
# (test::buildToolModel) depend on it as well as on the plugin.
element_test_exes = {}
element_test_depends = {}
elements_using_tool = ['states', 'keyframesrc', 'hierrecon', 'hmcmsynth']
foreach e : ['mfcc', 'clipsrc', 'states', 'landmarktrack', 'keyframesrc', 'hierrecon', 'bgcompose', 'stream_caps', 'hmcmsynth']
  src = e + '.cpp'
  exe = executable('test_element_' + e, src,
    dependencies: [test_common_dep, gst_dep, gstcheck_dep, gstaudio_dep, gstvideo_dep, gstapp_dep, hierface_gst_dep])
  depends = e in elements_using_tool ? [hierface_plugin, hierface_tool] : [hierface_plugin]
  test('elements/' + e, exe, env: test_env, timeout: 600, suite: 'elements', depends: depends)
  element_test_exes += {e: exe}
  element_test_depends += {e: depends}
endforeach

# landmarktrack under valgrind, on the tests that read landmark files (dlib
# takes ≈16 s just to load its predictor under valgrind, docs/platform.md).
valgrind = find_program('valgrind', required: false)
if valgrind.found() and 'landmarktrack' in element_test_exes
  test('valgrind/landmarktrack', valgrind,
    args: ['--error-exitcode=1', '--leak-check=full', '--errors-for-leak-kinds=definite',
           '--suppressions=/usr/share/glib-2.0/valgrind/glib.supp',
           '--suppressions=' + meson.current_source_dir() / 'valgrind.supp',
           element_test_exes['landmarktrack'], '--gtest_filter=*LandmarkFile*'],
    env: test_env, timeout: 1200, suite: 'valgrind', depends: [hierface_plugin])
endif

# mfcc under valgrind: the whole element test (≈10 s), GLib's suppressions
# plus ours (Debian ships none for GStreamer), G_SLICE=always-malloc so that
# GLib's slices do not hide leaks.
if valgrind.found() and 'mfcc' in element_test_exes
  test('valgrind/mfcc', valgrind,
    args: ['--error-exitcode=1', '--leak-check=full', '--errors-for-leak-kinds=definite',
           '--suppressions=/usr/share/glib-2.0/valgrind/glib.supp',
           '--suppressions=' + meson.current_source_dir() / 'valgrind.supp',
           element_test_exes['mfcc']],
    env: test_env, timeout: 600, suite: 'valgrind', depends: [hierface_plugin])
endif

# hierrecon under valgrind on a few fast tests (≈1 min: loading the model
# dominates, ≈10 s per harness; the timing and pipeline tests are left out).
if valgrind.found() and 'hierrecon' in element_test_exes
  test('valgrind/hierrecon', valgrind,
    args: ['--error-exitcode=1', '--leak-check=full', '--errors-for-leak-kinds=definite',
           '--suppressions=/usr/share/glib-2.0/valgrind/glib.supp',
           '--suppressions=' + meson.current_source_dir() / 'valgrind.supp',
           element_test_exes['hierrecon'],
           '--gtest_filter=*NonFinite*:*BadKeyframe*:*EosFlushes*'],
    env: test_env, timeout: 600, suite: 'valgrind', depends: element_test_depends['hierrecon'])
endif

# keyframesrc, bgcompose and hmcmsynth under valgrind, on the tests that run
# their streaming paths (start/stop, seeks, errors; formats, face EOS, the
# I420 plane helpers; segmentation, GAP, flushing).
valgrind_filters = {
  'keyframesrc': '*BufferCount*:*Seek*:*BadFiles*',
  'bgcompose': '*FaceEosHoldAndStop*:*CapsAndBitIdenticalPassThrough/4:*FaceCompositedWhereExpected/1:I420Frame.*',
  'hmcmsynth': '*Refuses*:*ResourceError*:*LongInput*:*GapFrames*:*Flush*',
}
foreach e, filter : valgrind_filters
  if valgrind.found() and e in element_test_exes
    test('valgrind/' + e, valgrind,
      args: ['--error-exitcode=1', '--leak-check=full', '--errors-for-leak-kinds=definite',
             '--suppressions=/usr/share/glib-2.0/valgrind/glib.supp',
             '--suppressions=' + meson.current_source_dir() / 'valgrind.supp',
             element_test_exes[e], '--gtest_filter=' + filter],
      env: test_env, timeout: 900, suite: 'valgrind', depends: element_test_depends[e])
  endif
endforeach
