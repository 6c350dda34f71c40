# One GoogleTest executable per lib module: tests/lib/test_<module>.cpp.
foreach m : ['core', 'stats', 'gmm', 'hmm', 'mlp', 'io', 'audio', 'synthetic', 'shape', 'track', 'texture', 'warp',
     'model', 'eval', 'eval_synthesis', 'animation', 'params_timeline', 'speech2face', 'streaming_decoder', 'render', 'compositor_region', 'footage',
     'reconstruct', 'png', 'detail', 'knn_regression', 'cvn', 'articulation', 'mcgurk', 'mcgurk_stimuli', 'model_selection', 'clip_training']
  src = 'test_' + m + '.cpp'
  # test_png decodes with OpenCV's imgcodecs, the independent reference.
  extra = m == 'png' ? [hierface_png_dep, opencv_imgcodecs_dep] : []
  exe = executable('test_' + m, src, dependencies: [test_common_dep] + extra)
  test('lib/' + m, exe, env: test_env, timeout: 600, suite: 'lib')
endforeach
