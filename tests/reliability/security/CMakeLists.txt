# Security checks of ropetrackd: no listening socket, LCM's ttl=0 default (code, shipped files, log,
# wire). The unit's exposure score is checked in tests/tools/service (service_systemd_test).
ropetrack_add_test(reliability_security_test SOURCES security_test.cpp LIBS ropetrack_service ropetrack_wire)
add_dependencies(reliability_security_test ropetrackd)
