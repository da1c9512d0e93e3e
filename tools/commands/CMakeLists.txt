# The `ropetrack` tool: main.cpp + one file per subcommand (src/commands/) and per benchmark
# (src/bench/), each registering itself with the registry.
add_executable(ropetrack
  src/main.cpp
  src/registry.cpp
  src/commands/accuracy.cpp
  src/commands/bench.cpp
  src/commands/config.cpp
  src/commands/demo.cpp
  src/commands/devices.cpp
  src/commands/eval.cpp
  src/commands/export.cpp
  src/commands/play.cpp
  src/commands/record.cpp
  src/commands/register.cpp
  src/commands/soak.cpp
  src/commands/synth.cpp
  src/commands/tune_colour.cpp
  src/commands/view.cpp
  src/bench/frame_encoding.cpp
  src/bench/front_end.cpp
  src/bench/registration.cpp
  src/bench/simulation.cpp
  src/bench/synth.cpp
  src/bench/tracker.cpp)
target_link_libraries(ropetrack PRIVATE
  ropetrack_offline ropetrack_service ropetrack_config ropetrack_driver ropetrack_synthetic
  ropetrack_formats ropetrack_wire ropetrack_estimator CLI11::CLI11 Threads::Threads
  opencv_highgui)  # view --live --window
add_dependencies(ropetrack ropetrack_synthetic_camera)  # `synthetic:` sources, loaded at run time
target_include_directories(ropetrack PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(ropetrack PRIVATE ROPETRACK_VERSION="${PROJECT_VERSION}")
ropetrack_warnings(ropetrack)
install(TARGETS ropetrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set_target_properties(ropetrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
