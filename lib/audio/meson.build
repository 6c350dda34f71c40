hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/audio_file.cpp',
  'src/cmn.cpp',
  'src/cvn.cpp',
  'src/deltas.cpp',
  'src/feature_stream.cpp',
  'src/mel_filterbank.cpp',
  'src/mfcc.cpp',
  'src/mfcc_options.cpp',
  'src/real_fft.cpp',
  'src/resample.cpp',
  'src/speech_pca.cpp',
)
