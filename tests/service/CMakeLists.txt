# ropetrackd: unit pieces, the pipeline in-process, and the daemon as a subprocess (end to end,
# systemd unit checks, the lcm-spy jar, the Python example).
ropetrack_add_test(service_unit_test SOURCES service_unit_test.cpp LIBS ropetrack_app)
ropetrack_add_test(service_daemon_test SOURCES service_daemon_test.cpp LIBS ropetrack_app)
