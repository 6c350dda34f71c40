hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/block_pca.cpp',
  'src/fixed_lag_viterbi.cpp',
  'src/gaussian.cpp',
  'src/gaussian_batch.cpp',
  'src/gmm.cpp',
  'src/hmm.cpp',
  'src/hmm_recursions.cpp',
  'src/kmeans.cpp',
  'src/mlp.cpp',
  'src/mixture_em.cpp',
  'src/nelder_mead.cpp',
  'src/pca.cpp',
  'src/pca_merge.cpp',
  'src/summary.cpp',
)
