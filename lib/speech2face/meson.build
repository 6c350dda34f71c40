# Speech-driven synthesis (thesis §5–§8): paired training data, speech
# context, the speech-appearance model (SAM), the hidden Markov
# coarticulation model (HMCM) with its trellis searches, the /synth group,
# its training from clips, model selection and whole-utterance decoding.
hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/clip_training.cpp',
  'src/fixed_lag_decoder.cpp',
  'src/gaussian_io.cpp',
  'src/hmcm.cpp',
  'src/hmcm_io.cpp',
  'src/knn_regression.cpp',
  'src/mlp_io.cpp',
  'src/mlp_regression.cpp',
  'src/model_selection.cpp',
  'src/sam.cpp',
  'src/sam_io.cpp',
  'src/speech_context.cpp',
  'src/streaming_decoder.cpp',
  'src/synth_model.cpp',
  'src/synthesiser.cpp',
  'src/training_set.cpp',
  'src/trellis.cpp',
)
