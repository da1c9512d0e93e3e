# File formats: the text track (export, evaluation, ground truth), point files (xyz / PLY / PCD,
# for `ropetrack register`), the TUM folder's index files and camera_info YAML, PNG/JPEG headers.
add_library(ropetrack_formats src/text_track.cpp src/point_file.cpp src/tum.cpp src/image_header.cpp src/input_file.cpp
            src/gripper_file.cpp)
add_library(ropetrack::formats ALIAS ropetrack_formats)
target_include_directories(ropetrack_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_formats PUBLIC ropetrack_estimator_core PRIVATE yaml-cpp)
ropetrack_warnings(ropetrack_formats)
