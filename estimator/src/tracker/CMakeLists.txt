# The closed-loop tracker (paper Fig. 1), joining the stage libraries.
add_library(ropetrack_estimator tracker.cpp tracker_config.cpp track_result.cpp end_anchor.cpp grasp.cpp
  rope_like_points.cpp)
add_library(ropetrack::estimator ALIAS ropetrack_estimator)
target_link_libraries(ropetrack_estimator PUBLIC ropetrack_perception ropetrack_registration ropetrack_simulation)
ropetrack_warnings(ropetrack_estimator)
