# The `freenect` source (libfreenect), its Kinect depth model and fakenect dumps.
#  freenect_unit_test     the real libfreenect (no Kinect here): model, registration, dumps,
#                         "no freenect device", `ropetrack devices`.
#  freenect_vdevice_test  a virtual Kinect v1 behind libfreenect's API (below).
#  freenect_fakenect_test the same binary kind, linked against libfreenect as usual, run with
#                         Debian's fakenect first on LD_LIBRARY_PATH (on its ctest entries only), so
#                         that fakenect's libfreenect.so.0.5 (same SONAME) is loaded in its place and
#                         replays the dumps the tests write from synthetic scenes.
pkg_get_variable(ROPETRACK_FREENECT_LIBDIR libfreenect libdir)
find_file(ROPETRACK_FAKENECT_LIBRARY libfreenect.so.0.5 PATHS ${ROPETRACK_FREENECT_LIBDIR}/fakenect
          NO_DEFAULT_PATH REQUIRED)
get_filename_component(ROPETRACK_FAKENECT_DIR ${ROPETRACK_FAKENECT_LIBRARY} DIRECTORY)

ropetrack_add_test(freenect_unit_test SOURCES freenect_unit_test.cpp LIBS ropetrack_driver ropetrack_synthetic)
add_dependencies(freenect_unit_test ropetrack)
target_compile_definitions(freenect_unit_test PRIVATE ROPETRACK_TOOL="$<TARGET_FILE:ropetrack>")

ropetrack_add_test(freenect_fakenect_test SOURCES freenect_fakenect_test.cpp
                   LIBS ropetrack_service ropetrack_offline ropetrack_config ropetrack_driver ropetrack_synthetic ropetrack_registration ropetrack_wire ropetrack_formats
                   ENVIRONMENT "LD_LIBRARY_PATH=${ROPETRACK_FAKENECT_DIR}")
add_dependencies(freenect_fakenect_test ropetrackd ropetrack)
target_include_directories(freenect_fakenect_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools/service)
target_compile_definitions(freenect_fakenect_test PRIVATE ROPETRACK_FAKENECT_DIR="${ROPETRACK_FAKENECT_DIR}")

# A virtual Kinect v1 behind libfreenect's API (registration data, unplug / replug, lost frames,
# clock wrap: what fakenect cannot replay), built as libfreenect.so.0.5 into its own folder and
# loaded in libfreenect's place by freenect_vdevice_test's ctest entries.
add_library(ropetrack_virtual_freenect SHARED virtual_freenect.cpp)
set_target_properties(ropetrack_virtual_freenect PROPERTIES OUTPUT_NAME freenect VERSION 0.5.3 SOVERSION 0.5
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/virtual_freenect)
ropetrack_warnings(ropetrack_virtual_freenect)
ropetrack_add_test(freenect_vdevice_test SOURCES freenect_vdevice_test.cpp LIBS ropetrack_driver
                   ENVIRONMENT "LD_LIBRARY_PATH=${CMAKE_CURRENT_BINARY_DIR}/virtual_freenect")
add_dependencies(freenect_vdevice_test ropetrack_virtual_freenect)
target_compile_definitions(freenect_vdevice_test PRIVATE
  ROPETRACK_VFREENECT_DIR="${CMAKE_CURRENT_BINARY_DIR}/virtual_freenect")
