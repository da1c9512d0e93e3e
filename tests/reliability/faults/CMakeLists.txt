# Fault tests of ropetrackd and `ropetrack record` (issue 8): recording under SIGTERM/SIGKILL at
# random moments and on a full disk, LCM publishing failing (bad URL, no route mid-run, a full
# socket send buffer), camera
# lost and back, a stalled source and the watchdog. The daemon runs as a child process.
ropetrack_add_test(faults_recording_test SOURCES faults_recording_test.cpp
                   LIBS ropetrack_service ropetrack_driver ropetrack_wire)
target_include_directories(faults_recording_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools/service)
add_dependencies(faults_recording_test ropetrackd ropetrack)

ropetrack_add_test(faults_publish_test SOURCES faults_publish_test.cpp LIBS ropetrack_wire)
target_include_directories(faults_publish_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools/service)
add_dependencies(faults_publish_test ropetrackd)
# the full-socket-buffer case needs a live camera: the virtual Kinect, with OpenNI2
if(ROPETRACK_WITH_OPENNI2)
  add_dependencies(faults_publish_test ropetrack_virtual_kinect)
  target_compile_definitions(faults_publish_test PRIVATE
    ROPETRACK_OPENNI2_PRIVATE_DIR="${ROPETRACK_OPENNI2_PRIVATE_DIR}")

  ropetrack_add_test(faults_vkinect_test SOURCES faults_vkinect_test.cpp LIBS ropetrack_wire)
  target_include_directories(faults_vkinect_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools/service)
  add_dependencies(faults_vkinect_test ropetrackd ropetrack_virtual_kinect)
  # libfaketime (Debian's libfaketime) steps the daemon's wall clock with the monotonic clock untouched.
  find_file(ROPETRACK_LIBFAKETIME libfaketime.so.1 PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/faketime
            NO_DEFAULT_PATH REQUIRED)
  target_compile_definitions(faults_vkinect_test PRIVATE
    ROPETRACK_OPENNI2_PRIVATE_DIR="${ROPETRACK_OPENNI2_PRIVATE_DIR}" ROPETRACK_LIBFAKETIME="${ROPETRACK_LIBFAKETIME}")
endif()

ropetrack_add_test(faults_signals_test SOURCES faults_signals_test.cpp LIBS ropetrack_service ropetrack_wire)
target_include_directories(faults_signals_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools/service)
add_dependencies(faults_signals_test ropetrackd)
# The offline commands' outputs (play, record, export, view): an output that is an input refused,
# temporary + rename, record's O_EXCL + flock, a full disk at the final flush, SIGINT/SIGTERM/SIGHUP.
ropetrack_add_test(faults_outputs_test SOURCES faults_outputs_test.cpp LIBS ropetrack_driver ropetrack_wire)
target_include_directories(faults_outputs_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/tools/service)
add_dependencies(faults_outputs_test ropetrack ropetrack_synthetic_camera)
