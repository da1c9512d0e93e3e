# systemd units, udev rules, the default config and the Python example: installed where a Debian
# user expects them (configure with -DCMAKE_INSTALL_PREFIX=/usr for a system install: units in
# /usr/lib/systemd/system, rules in /usr/lib/udev/rules.d, config in /etc/ropetrack).
set(ROPETRACK_SYSTEMD_UNIT_DIR ${CMAKE_INSTALL_PREFIX}/lib/systemd/system CACHE PATH "where the systemd units go")
set(ROPETRACK_UDEV_RULES_DIR ${CMAKE_INSTALL_PREFIX}/lib/udev/rules.d CACHE PATH "where the udev rules go")
set(ROPETRACK_CONFIG_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/ropetrack)

# The [Service] settings both units share (hardening, watchdog, restart policy).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/service-common.conf ROPETRACK_UNIT_SERVICE_COMMON)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service-common.conf)

foreach(unit ropetrackd.service ropetrackd@.service)
  # Installed units: ExecStart in the install prefix.
  configure_file(${unit}.in ${CMAKE_CURRENT_BINARY_DIR}/${unit} @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${unit} DESTINATION ${ROPETRACK_SYSTEMD_UNIT_DIR})
endforeach()

# Copies whose ExecStart is the binary in this build tree, for `systemd-analyze verify` in the tests
# (verify needs the executable to exist).
set(CMAKE_INSTALL_FULL_SBINDIR_SAVED ${CMAKE_INSTALL_FULL_SBINDIR})
set(CMAKE_INSTALL_FULL_SBINDIR ${PROJECT_BINARY_DIR}/tools)
foreach(unit ropetrackd.service ropetrackd@.service)
  configure_file(${unit}.in ${CMAKE_CURRENT_BINARY_DIR}/build-tree/${unit} @ONLY)
endforeach()
set(CMAKE_INSTALL_FULL_SBINDIR ${CMAKE_INSTALL_FULL_SBINDIR_SAVED})

file(GLOB ROPETRACK_UDEV_RULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/udev/*.rules)
if(ROPETRACK_UDEV_RULES)
  install(FILES ${ROPETRACK_UDEV_RULES} DESTINATION ${ROPETRACK_UDEV_RULES_DIR})
endif()

install(FILES ${PROJECT_SOURCE_DIR}/etc/ropetrack.yaml DESTINATION ${ROPETRACK_CONFIG_DIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/examples/python/rope_state_client.py
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/python)
# The generated Python LCM types (packages `ropetrack`, `bot_core`) where Debian's python3 finds
# them, so the example runs with `pip install lcm` (or python3-lcm) and nothing else.
if(ROPETRACK_LCM_PYTHON_DIR)
  install(DIRECTORY ${ROPETRACK_LCM_PYTHON_DIR}/ DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/python3/dist-packages
          FILES_MATCHING PATTERN "*.py")
endif()
