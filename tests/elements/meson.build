# One GstHarness + GoogleTest executable per element: tests/elements/<element>.cpp.
element_test_exes = {}
foreach e : ['mfcc', 'clipsrc', 'states', 'landmarktrack', 'keyframesrc', 'hierrecon', 'bgcompose', 'hmcmsynth']
  src = e + '.cpp'
  exe = executable('test_element_' + e, src,
    dependencies: [test_common_dep, gst_dep, gstcheck_dep, gstaudio_dep, gstvideo_dep, gstapp_dep, hierface_gst_dep])
  test('elements/' + e, exe, env: test_env, timeout: 600, suite: 'elements', depends: [hierface_plugin])
  element_test_exes += {e: exe}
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
# dominates, ≈10 s per harness; the ten-minute timing tests are left out).
if valgrind.found() and 'hierrecon' in element_test_exes
  test('valgrind/hierrecon', valgrind,
    args: ['--error-exitcode=1', '--leak-check=full', '--errors-for-leak-kinds=definite',
           '--suppressions=/usr/share/glib-2.0/valgrind/glib.supp',
           '--suppressions=' + meson.current_source_dir() / 'valgrind.supp',
           element_test_exes['hierrecon'],
           '--gtest_filter=*NonFinite*:*BadKeyframe*:*EosFlushes*'],
    env: test_env, timeout: 600, suite: 'valgrind', depends: [hierface_plugin])
endif

# keyframesrc, bgcompose and hmcmsynth under valgrind, on the tests that run
# their streaming paths (start/stop, seeks, errors; formats, face EOS;
# segmentation, GAP, flushing).
valgrind_filters = {
  'keyframesrc': '*BufferCount*:*Seek*:*BadFiles*',
  'bgcompose': '*FaceEosHoldAndStop*:*CapsAndBitIdenticalPassThrough/4:*FaceCompositedWhereExpected/1',
  'hmcmsynth': '*Refuses*:*ResourceError*:*LongInput*:*GapFrames*:*Flush*',
}
foreach e, filter : valgrind_filters
  if valgrind.found() and e in element_test_exes
    test('valgrind/' + e, valgrind,
      args: ['--error-exitcode=1', '--leak-check=full', '--errors-for-leak-kinds=definite',
             '--suppressions=/usr/share/glib-2.0/valgrind/glib.supp',
             '--suppressions=' + meson.current_source_dir() / 'valgrind.supp',
             element_test_exes[e], '--gtest_filter=' + filter],
      env: test_env, timeout: 900, suite: 'valgrind', depends: [hierface_plugin])
  endif
endforeach
