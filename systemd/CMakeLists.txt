# systemd units, udev rules, the default config and the Python example: installed where a Debian
# user expects them (the presets configure CMAKE_INSTALL_PREFIX=/usr, a system install and the
# .deb: units in /usr/lib/systemd/system, rules in /usr/lib/udev/rules.d, config in /etc/ropetrack).
# The config lives in /etc/ropetrack whatever the prefix (the daemon's default --config, and where
# an admin looks); systemd reads units from /usr/local/lib/systemd/system too, but udev reads rules
# only from /usr/lib/udev/rules.d and /etc/udev/rules.d.
# These defaults follow CMAKE_INSTALL_PREFIX when it changes (e.g. to the release preset's /usr),
# unless set by hand to something else.
function(ropetrack_prefix_path var default doc)
  if(NOT DEFINED _ROPETRACK_DEFAULT_${var} OR "${${var}}" STREQUAL "${_ROPETRACK_DEFAULT_${var}}")
    set(${var} "${default}" CACHE PATH "${doc}" FORCE)
  endif()
  set(_ROPETRACK_DEFAULT_${var} "${default}" CACHE INTERNAL "")
endfunction()
ropetrack_prefix_path(ROPETRACK_SYSTEMD_UNIT_DIR ${CMAKE_INSTALL_PREFIX}/lib/systemd/system "where the systemd units go")
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(ropetrack_udev_default /usr/lib/udev/rules.d)
else()
  set(ropetrack_udev_default /etc/udev/rules.d)
endif()
ropetrack_prefix_path(ROPETRACK_UDEV_RULES_DIR ${ropetrack_udev_default} "where the udev rules go")
set(ROPETRACK_CONFIG_DIR /etc/ropetrack CACHE PATH "where ropetrack.yaml goes (the units' --config)")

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

# 50-: before Debian's 60-libopenni2-0.rules and 60-libfreenect0.5.rules, which give the same ids
# MODE:="0666" (final); our rules' own MODE:= / GROUP:= come first and stay (tests/packaging checks
# the order against the rule files installed on the machine).
set(ROPETRACK_UDEV_RULES_NAME 50-ropetrack-cameras.rules CACHE INTERNAL "")
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/udev/${ROPETRACK_UDEV_RULES_NAME} DESTINATION ${ROPETRACK_UDEV_RULES_DIR})

install(FILES ${PROJECT_SOURCE_DIR}/etc/ropetrack.yaml DESTINATION ${ROPETRACK_CONFIG_DIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/examples/python/rope_state_client.py
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/python)
# The generated Python LCM types (package `ropetrack`, with our bot_core copies private inside it
# as ropetrack/_bot_core_compat, see lcmtypes/python_package.cmake) where Debian's python3 finds
# them, so the example runs with `pip install lcm` and nothing else.
# Debian's python3 reads /usr/lib/python3/dist-packages and /usr/local/lib/python3.X/dist-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(ropetrack_python_default /usr/lib/python3/dist-packages)
else()
  find_package(Python3 COMPONENTS Interpreter QUIET)
  set(ropetrack_python_default
      ${CMAKE_INSTALL_PREFIX}/lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
ropetrack_prefix_path(ROPETRACK_PYTHON_DIR ${ropetrack_python_default} "where the generated Python LCM types go")
if(ROPETRACK_LCM_PYTHON_DIR)
  install(DIRECTORY ${ROPETRACK_LCM_PYTHON_DIR}/ DESTINATION ${ROPETRACK_PYTHON_DIR} FILES_MATCHING PATTERN "*.py")
endif()
