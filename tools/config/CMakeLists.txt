# The one config file: YAML load through the options' visit protocol, `--set key=value`
# overrides, the documented defaults as YAML, and the daemon's own section.
add_library(ropetrack_config src/config.cpp src/options_io.cpp src/daemon_options.cpp src/log_level.cpp
  src/colour_hint.cpp)
add_library(ropetrack::config ALIAS ropetrack_config)
target_include_directories(ropetrack_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_config PUBLIC ropetrack_estimator yaml-cpp)
ropetrack_warnings(ropetrack_config)
