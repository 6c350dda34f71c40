# One GoogleTest executable per lib module: tests/lib/test_<module>.cpp.
foreach m : ['core', 'stats', 'gmm', 'hmm', 'io', 'audio', 'synthetic', 'shape', 'track', 'texture', 'warp',
     'model', 'eval', 'animation', 'render', 'reconstruct']
  src = 'test_' + m + '.cpp'
  exe = executable('test_' + m, src, dependencies: [test_common_dep])
  test('lib/' + m, exe, env: test_env, timeout: 600, suite: 'lib')
endforeach
