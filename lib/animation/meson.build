# Animation: keyframes (keyframes.hpp) and parameter trajectories over time
# (params_timeline.hpp: resampling to a frame rate; params_cleaner.hpp:
# NaN/clamp, stream layout, keyframes added); SAM/HMCM join here.
# nlohmann::json (header-only) reads keyframe files; the top-level
# meson.build adds json_dep to hf_lib_deps.
json_dep = dependency('nlohmann_json', version: '>= 3.9', include_type: 'system')
hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/blink_schedule.cpp',
  'src/keyframe_file.cpp',
  'src/keyframe_presets.cpp',
  'src/keyframe_player.cpp',
  'src/keyframe_target.cpp',
  'src/keyframe_targets_model.cpp',
  'src/keyframes.cpp',
  'src/params_cleaner.cpp',
  'src/params_nodes_model.cpp',
  'src/params_timeline.cpp',
)
