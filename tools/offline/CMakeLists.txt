# Offline work on recordings and scenes: playback through the tracker, evaluation against ground
# truth (and the scene families' accuracy runs), overlays, and the soak loop; the live view of a running daemon (`view --live`: the
# overlay of its LCM messages, and the MJPEG-over-HTTP server).
add_library(ropetrack_offline src/playback.cpp src/evaluation.cpp src/overlay.cpp src/soak.cpp src/output_files.cpp
  src/live_view.cpp src/mjpeg_server.cpp src/family_accuracy.cpp src/mask_view.cpp
  src/evaluation_plot.cpp src/progress_line.cpp src/track_text.cpp)
add_library(ropetrack::offline ALIAS ropetrack_offline)
target_include_directories(ropetrack_offline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_offline
  PUBLIC ropetrack_driver ropetrack_formats ropetrack_wire ropetrack_estimator ropetrack_config
  PUBLIC Threads::Threads
  PRIVATE ropetrack_synthetic opencv_imgproc opencv_imgcodecs)
ropetrack_warnings(ropetrack_offline)
