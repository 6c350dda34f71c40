# Evaluation: the lip-sync judge (judge.hpp), blinks in eye-open
# trajectories (blinks.hpp), face-region PSNR (face_psnr.hpp) and SSIM
# (ssim.hpp), picture sharpness and flicker against the original
# (sharpness.hpp, detail_meter.hpp); the McGurk perceptual test (mcgurk.hpp)
# with its statistics (rm_anova.hpp, binomial_test.hpp); the speech-driven
# synthesis evaluation (synthesis_eval.hpp, synthesis_configs.hpp,
# cross_validation.hpp) and the figures of a resynthesised clip (resynth_figures.hpp).
hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/articulation.cpp',
  'src/binomial_test.cpp',
  'src/blinks.cpp',
  'src/cross_validation.cpp',
  'src/detail_meter.cpp',
  'src/face_fit.cpp',
  'src/face_psnr.cpp',
  'src/ssim.cpp',
  'src/judge.cpp',
  'src/judge_json.cpp',
  'src/json_reader.cpp',
  'src/loudness_baseline.cpp',
  'src/mcgurk_analysis.cpp',
  'src/mcgurk_manifest.cpp',
  'src/mcgurk_report.cpp',
  'src/mcgurk_results.cpp',
  'src/mcgurk_stimuli.cpp',
  'src/mcgurk_tuples.cpp',
  'src/rm_anova.cpp',
  'src/resynth_figures.cpp',
  'src/sharpness.cpp',
  'src/silence.cpp',
  'src/synthesis_configs.cpp',
  'src/synthesis_eval.cpp',
  'src/trajectory.cpp',
)
