# ropetrackd: unit pieces, the pipeline in-process, and the daemon as a subprocess (end to end,
# systemd unit checks, the lcm-spy jar, the Python example).
ropetrack_add_test(service_unit_test SOURCES service_unit_test.cpp LIBS ropetrack_service)
ropetrack_add_test(service_daemon_test SOURCES service_daemon_test.cpp LIBS ropetrack_service)
ropetrack_add_test(service_e2e_test SOURCES service_e2e_test.cpp LIBS ropetrack_synthetic ropetrack_registration ropetrack_wire)
add_dependencies(service_e2e_test ropetrackd ropetrack)
ropetrack_add_test(service_systemd_test SOURCES service_systemd_test.cpp LIBS ropetrack_wire)
add_dependencies(service_systemd_test ropetrackd)

# The Python client runs in the venv that scripts/setup.sh makes with Debian's python3.
set(ROPETRACK_PYTHON ${PROJECT_SOURCE_DIR}/build/venv/bin/python3 CACHE FILEPATH "python3 with the lcm module")
find_file(ROPETRACK_JCHART2D_JAR jchart2d.jar PATHS /usr/share/java)
ropetrack_add_test(service_clients_test SOURCES service_clients_test.cpp LIBS ropetrack_wire)
add_dependencies(service_clients_test ropetrackd ropetrack_lcmtypes_gen gripper_publisher)
target_compile_definitions(service_clients_test PRIVATE
  ROPETRACK_TYPES_JAR="${ROPETRACK_TYPES_JAR}" ROPETRACK_BOT_CORE_COMPAT_JAR="${ROPETRACK_BOT_CORE_COMPAT_JAR}"
  ROPETRACK_LCM_JAR="${LCM_JAR}"
  ROPETRACK_JCHART2D_JAR="${ROPETRACK_JCHART2D_JAR}" ROPETRACK_LCM_PYTHON_DIR="${ROPETRACK_LCM_PYTHON_DIR}"
  ROPETRACK_PYTHON="${ROPETRACK_PYTHON}")

# The virtual Kinect (driver/virtual_kinect) through ropetrackd: an OpenNI2 driver plugin.
if(ROPETRACK_WITH_OPENNI2)
  ropetrack_add_test(service_vkinect_test SOURCES service_vkinect_test.cpp
                     LIBS ropetrack_synthetic ropetrack_registration ropetrack_wire)
  add_dependencies(service_vkinect_test ropetrackd ropetrack_virtual_kinect)
  target_compile_definitions(service_vkinect_test PRIVATE
    ROPETRACK_OPENNI2_PRIVATE_DIR="${ROPETRACK_OPENNI2_PRIVATE_DIR}")
endif()
