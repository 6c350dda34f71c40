hf_lib_incdirs += include_directories('include')

# dlib bootstrap, the method facade (landmark_tracker) and the DSM tracker
# (thesis §4.3): options/model, profile sampling, per-region search.
hf_lib_sources += files(
  'src/dlib_predictor_cache.cpp',
  'src/dlib_landmarker.cpp',
  'src/landmark_tracker.cpp',
  'src/clip_tracking.cpp',
  'src/footage_track.cpp',
  'src/dsm_model.cpp',
  'src/dsm_tracker.cpp',
  'src/profile_model.cpp',
  'src/region_model.cpp',
  'src/region_search.cpp',
)
