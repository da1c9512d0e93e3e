# Offline work on recordings and scenes: playback through the tracker, evaluation against ground
# truth, overlays, and the soak loop.
add_library(ropetrack_offline src/playback.cpp src/evaluation.cpp src/overlay.cpp src/soak.cpp src/output_files.cpp)
add_library(ropetrack::offline ALIAS ropetrack_offline)
target_include_directories(ropetrack_offline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_offline
  PUBLIC ropetrack_driver ropetrack_formats ropetrack_wire ropetrack_estimator
  PRIVATE ropetrack_synthetic opencv_imgproc)
ropetrack_warnings(ropetrack_offline)
