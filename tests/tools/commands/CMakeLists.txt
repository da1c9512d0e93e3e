# `ropetrack register` prints exactly what the library computes.
ropetrack_add_test(registration_cli_test SOURCES register_cli_test.cpp LIBS ropetrack_estimator ropetrack_formats)
add_dependencies(registration_cli_test ropetrack)
target_include_directories(registration_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/estimator/registration)
target_compile_definitions(registration_cli_test PRIVATE ROPETRACK_TOOL="$<TARGET_FILE:ropetrack>")
