# OpenNI2 tests: the virtual-Kinect tests load the project's OpenNI2 driver plugin from the private directory in the build tree (RPATH below), so
# only the virtual Kinect and OpenNI2's file device are seen: no root, nothing installed.
ropetrack_add_test(openni_virtual_kinect_test SOURCES virtual_kinect_test.cpp
                   LIBS ropetrack_driver ropetrack_synthetic)
set_target_properties(openni_virtual_kinect_test PROPERTIES BUILD_RPATH "${ROPETRACK_OPENNI2_PRIVATE_DIR}")
add_dependencies(openni_virtual_kinect_test ropetrack_virtual_kinect ropetrack)
target_compile_definitions(openni_virtual_kinect_test PRIVATE
  ROPETRACK_OPENNI2_PRIVATE_DIR="${ROPETRACK_OPENNI2_PRIVATE_DIR}"
  ROPETRACK_TOOL="$<TARGET_FILE:ropetrack>")
