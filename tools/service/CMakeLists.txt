# ropetrackd: the daemon (capture, tracking and publishing threads), its queues, the LCM
# publisher, the recorder, sd_notify and journald logging; and the `ropetrackd` executable.
add_library(ropetrack_service
  src/daemon.cpp src/gripper_input.cpp src/lcm_publisher.cpp src/recorder.cpp src/sd_notify.cpp src/logging.cpp)
add_library(ropetrack::service ALIAS ropetrack_service)
target_include_directories(ropetrack_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_service
  PUBLIC ropetrack_config ropetrack_driver ropetrack_wire ropetrack_estimator Threads::Threads)
ropetrack_warnings(ropetrack_service)

add_executable(ropetrackd src/ropetrackd_main.cpp)
target_link_libraries(ropetrackd PRIVATE ropetrack_service CLI11::CLI11)
add_dependencies(ropetrackd ropetrack_synthetic_camera)  # `synthetic:` sources, loaded at run time
target_compile_definitions(ropetrackd PRIVATE ROPETRACK_VERSION="${PROJECT_VERSION}")
ropetrack_warnings(ropetrackd)
install(TARGETS ropetrackd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
# Both executables sit in build/<preset>/tools/, the path the README and the scripts use.
set_target_properties(ropetrackd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
