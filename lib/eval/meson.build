# Evaluation: the lip-sync judge (judge.hpp), blinks in eye-open
# trajectories (blinks.hpp) and face-region PSNR (face_psnr.hpp).
hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/blinks.cpp',
  'src/face_psnr.cpp',
  'src/judge.cpp',
  'src/judge_json.cpp',
  'src/loudness_baseline.cpp',
  'src/silence.cpp',
  'src/trajectory.cpp',
)
