# Shared GStreamer glue: media reader (clipsrc), writer, stream caps, frame
# wrapping and I420 planes, the landmarks meta, the re-dub job.
hierface_gst_sources += files(
  'src/media_reader.cpp',
  'src/clipsrc_bin.cpp',
  'src/concealed_frames.cpp',
  'src/media_writer.cpp',
  'src/stream_caps.cpp',
  'src/frame_wrap.cpp',
  'src/i420_frame.cpp',
  'src/landmarks_meta.cpp',
  'src/params_caps.cpp',
  'src/caps_query.cpp',
  'src/model_element.cpp',
)
# The re-dub job of `hierface redub` (one pipeline in-process) and loading
# the plugin into the command line's own process.
hierface_gst_sources += files(
  'src/redub_model.cpp',
  'src/redub_pipeline.cpp',
  'src/hierface_elements.cpp',
)
