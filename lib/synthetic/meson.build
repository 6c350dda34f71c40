# The synthetic speaker: a face drawn from exact iBUG-68 landmarks, driven by
# espeak-ng speech, written as a GRID-style corpus. Test and demo data, so a
# library of its own beside libhierface (which never links it). Frames are
# written through lib/png, not OpenCV's imgcodecs.
hf_synthetic_lib = static_library('hierface-synthetic', files(
    'src/rng.cpp',
    'src/face_model.cpp',
    'src/face_renderer.cpp',
    'src/drive.cpp',
    'src/grid_speech.cpp',
    'src/speaker.cpp',
    'src/corpus.cpp',
  ),
  include_directories: include_directories('include'),
  dependencies: [hierface_dep, hierface_png_dep, sndfile_dep],
  pic: true)
hierface_synthetic_dep = declare_dependency(link_with: hf_synthetic_lib,
  include_directories: include_directories('include'),
  dependencies: [hierface_dep, hierface_png_dep])
