ropetrack_add_test(sources_test SOURCES tum_source_test.cpp lcm_codec_test.cpp text_track_test.cpp
  LIBS ropetrack_driver ropetrack_synth)
