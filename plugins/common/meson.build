# Shared GStreamer glue; each file is listed once it exists.
foreach f : ['src/media_reader.cpp', 'src/clipsrc_bin.cpp', 'src/media_writer.cpp', 'src/stream_caps.cpp', 'src/frame_wrap.cpp', 'src/landmarks_meta.cpp',
          'src/params_caps.cpp', 'src/caps_query.cpp']
  if fs.exists(f)
    hierface_gst_sources += files(f)
  endif
endforeach
