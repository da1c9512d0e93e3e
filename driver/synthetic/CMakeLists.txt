# Synthetic RGB-D scenes with ground truth (a synthetic scene is a camera): the `synthetic:`
# source, the virtual Kinect plugin, `ropetrack synth` and the tests render them.
add_library(ropetrack_synthetic src/scene.cpp src/scripts.cpp src/physics_scripts.cpp src/physics_staging.cpp
  src/family_scenes.cpp src/tum.cpp src/rope_physics.cpp)
add_library(ropetrack::synthetic ALIAS ropetrack_synthetic)
target_include_directories(ropetrack_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_synthetic PUBLIC ropetrack_estimator_core PRIVATE ropetrack_formats)
ropetrack_warnings(ropetrack_synthetic)
