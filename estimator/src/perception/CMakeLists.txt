add_library(ropetrack_perception
  segmentation.cpp foreground_mask.cpp recovery.cpp downsample.cpp table_plane.cpp front_end.cpp
  colour_survey.cpp)
add_library(ropetrack::perception ALIAS ropetrack_perception)
target_link_libraries(ropetrack_perception PUBLIC ropetrack_estimator_core)
ropetrack_warnings(ropetrack_perception)
