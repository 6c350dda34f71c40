hf_lib_incdirs += include_directories('include')

# dlib bootstrap and the method facade (landmark_tracker). The facade links
# the thesis tracker when its sources are present (HF_HAVE_DSM).
foreach f : ['src/dlib_predictor_cache.cpp', 'src/dlib_landmarker.cpp', 'src/landmark_tracker.cpp']
  if fs.exists(f)
    hf_lib_sources += files(f)
  endif
endforeach
track_conf = configuration_data()
track_conf.set10('HF_HAVE_DSM', fs.exists('src/dsm_tracker.cpp'))
configure_file(output: 'hierface_track_config.h', configuration: track_conf)
hf_lib_incdirs += include_directories('.')

# DSM tracker (thesis §4.3): options/model, profile sampling, per-region search.
hf_lib_sources += files(
  'src/dsm_model.cpp',
  'src/dsm_tracker.cpp',
  'src/profile_model.cpp',
  'src/region_model.cpp',
  'src/region_search.cpp',
)
