ropetrack_add_test(synth_test SOURCES synth_test.cpp LIBS ropetrack_synth ropetrack_io)
