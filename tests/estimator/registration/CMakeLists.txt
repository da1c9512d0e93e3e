set(REGISTRATION_TEST_SOURCES mlle_test.cpp spr_test.cpp postprocess_test.cpp initialization_test.cpp)
set(REGISTRATION_TEST_LIBS ropetrack_registration)
if(TARGET ropetrack_io AND EXISTS ${PROJECT_SOURCE_DIR}/driver/src/point_file.cpp)
  list(APPEND REGISTRATION_TEST_SOURCES point_file_test.cpp)
  list(APPEND REGISTRATION_TEST_LIBS ropetrack_io)
endif()
ropetrack_add_test(registration_test SOURCES ${REGISTRATION_TEST_SOURCES} LIBS ${REGISTRATION_TEST_LIBS})

# Scenes rendered by the synth library (skipped until it exists).
if(TARGET ropetrack_synth AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synth_test.cpp)
  ropetrack_add_test(registration_synth_test SOURCES synth_test.cpp
    LIBS ropetrack_registration ropetrack_synth opencv_imgproc)
endif()

# `ropetrack register` prints exactly what the library computes.
if(TARGET ropetrack AND TARGET ropetrack_io)
  ropetrack_add_test(registration_cli_test SOURCES cli_test.cpp LIBS ropetrack_registration ropetrack_io)
  add_dependencies(registration_cli_test ropetrack)
  target_compile_definitions(registration_cli_test PRIVATE ROPETRACK_TOOL="$<TARGET_FILE:ropetrack>")
endif()
