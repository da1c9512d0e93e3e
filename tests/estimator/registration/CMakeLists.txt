ropetrack_add_test(registration_test SOURCES mlle_test.cpp spr_test.cpp postprocess_test.cpp initialization_test.cpp
  single_registration_test.cpp pin_test.cpp
  LIBS ropetrack_registration)

# Registration alone on scenes rendered by the synthetic library.
ropetrack_add_test(registration_synth_test SOURCES synth_test.cpp
  LIBS ropetrack_registration ropetrack_synthetic opencv_imgproc)
