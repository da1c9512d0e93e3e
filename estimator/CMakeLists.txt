# The estimator: a pure library (Eigen/OpenCV values in, values out; no I/O, clocks or printing).
add_library(ropetrack_estimator_core src/frame.cpp src/grippers.cpp)
add_library(ropetrack::estimator_core ALIAS ropetrack_estimator_core)
target_include_directories(ropetrack_estimator_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_estimator_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS})
target_include_directories(ropetrack_estimator_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
ropetrack_warnings(ropetrack_estimator_core)

# One folder (and one library target) per stage.
add_subdirectory(src/perception)
add_subdirectory(src/registration)
add_subdirectory(src/simulation)
add_subdirectory(src/tracker)
