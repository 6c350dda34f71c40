# One GstHarness + GoogleTest executable per element: tests/elements/<element>.cpp.
foreach e : ['mfcc', 'clipsrc', 'states']
  src = e + '.cpp'
  if fs.exists(src)
    exe = executable('test_element_' + e, src,
      dependencies: [test_common_dep, gst_dep, gstcheck_dep, gstaudio_dep, gstvideo_dep, gstapp_dep, hierface_gst_dep])
    test('elements/' + e, exe, env: test_env, timeout: 600, suite: 'elements', depends: [hierface_plugin])
  endif
endforeach
