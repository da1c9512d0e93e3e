# What a Debian install needs besides the binaries: man pages and the bash completion generated
# from the tools' --help, the README (where the units' Documentation= points), the licence, and the
# .deb itself (CPack, `cpack --config build/release/CPackConfig.cmake`; tests/packaging builds and
# inspects it).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(HELP2MAN help2man REQUIRED)
find_program(GZIP gzip REQUIRED)

set(man ${CMAKE_CURRENT_BINARY_DIR}/man)
set(ROPETRACK_MAN_DIR ${man} CACHE INTERNAL "the generated man pages (uncompressed and .gz)")
set(ROPETRACK_BASH_COMPLETION ${CMAKE_CURRENT_BINARY_DIR}/bash-completion/ropetrack CACHE INTERNAL "")
set(man_name "real-time rope state estimation from an RGB-D camera")

# ropetrack(1): help2man over `ropetrack --help`, with a COMMANDS section holding every
# subcommand's usage and flags (help_docs.py, from `ropetrack <command> --help`); the bash
# completion comes from the same help texts. Both follow the registry: a new command needs no edit here.
add_custom_command(
  OUTPUT ${man}/ropetrack.1 ${man}/ropetrack.1.gz ${ROPETRACK_BASH_COMPLETION}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${man} ${CMAKE_CURRENT_BINARY_DIR}/bash-completion
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/help_docs.py --tool $<TARGET_FILE:ropetrack>
          --h2m ${man}/ropetrack.h2m --completion ${ROPETRACK_BASH_COMPLETION}
  # help2man runs `ropetrack --help` through PATH, so the usage lines say "ropetrack", not a build path.
  COMMAND ${CMAKE_COMMAND} -E env PATH=$<TARGET_FILE_DIR:ropetrack>:$ENV{PATH}
          ${HELP2MAN} --no-info --no-discard-stderr --section=1 --name=${man_name}
          --include=${man}/ropetrack.h2m --output=${man}/ropetrack.1 ropetrack
  COMMAND ${GZIP} -9nf -k ${man}/ropetrack.1
  DEPENDS ropetrack ${CMAKE_CURRENT_SOURCE_DIR}/help_docs.py
  COMMENT "help2man + bash completion: ropetrack"
  VERBATIM)
add_custom_command(
  OUTPUT ${man}/ropetrackd.8 ${man}/ropetrackd.8.gz
  COMMAND ${CMAKE_COMMAND} -E make_directory ${man}
  COMMAND ${CMAKE_COMMAND} -E env PATH=$<TARGET_FILE_DIR:ropetrackd>:$ENV{PATH}
          ${HELP2MAN} --no-info --no-discard-stderr --section=8 --name=${man_name}
          --include=${CMAKE_CURRENT_SOURCE_DIR}/man/ropetrackd.h2m --output=${man}/ropetrackd.8 ropetrackd
  COMMAND ${GZIP} -9nf -k ${man}/ropetrackd.8
  DEPENDS ropetrackd ${CMAKE_CURRENT_SOURCE_DIR}/man/ropetrackd.h2m
  COMMENT "help2man: ropetrackd"
  VERBATIM)
add_custom_command(
  OUTPUT ${man}/ropetrack-spy.1.gz
  COMMAND ${CMAKE_COMMAND} -E make_directory ${man}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/man/ropetrack-spy.1 ${man}/ropetrack-spy.1
  COMMAND ${GZIP} -9nf -k ${man}/ropetrack-spy.1
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/man/ropetrack-spy.1
  VERBATIM)
add_custom_target(ropetrack_docs ALL
  DEPENDS ${man}/ropetrack.1.gz ${man}/ropetrackd.8.gz ${man}/ropetrack-spy.1.gz ${ROPETRACK_BASH_COMPLETION})

install(FILES ${man}/ropetrack.1.gz ${man}/ropetrack-spy.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${man}/ropetrackd.8.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)
install(FILES ${ROPETRACK_BASH_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
# The units' Documentation=file://${CMAKE_INSTALL_FULL_DOCDIR}/README.md (systemd/*.service.in);
# the docs it links to beside it, as in the repository; the licence as Debian's copyright file.
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
# Every doc the README links (tests/packaging checks the .deb against the README's links).
install(FILES
  ${PROJECT_SOURCE_DIR}/docs/design.md ${PROJECT_SOURCE_DIR}/docs/spr.md ${PROJECT_SOURCE_DIR}/docs/simulation.md
  ${PROJECT_SOURCE_DIR}/docs/synthetic.md ${PROJECT_SOURCE_DIR}/docs/performance.md
  ${PROJECT_SOURCE_DIR}/docs/accuracy.md ${PROJECT_SOURCE_DIR}/docs/reliability.md
  ${PROJECT_SOURCE_DIR}/docs/cameras.md ${PROJECT_SOURCE_DIR}/docs/packaging.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME copyright)
# Debian policy 12.5: every package has its copyright file, ropetrack-dev too.
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/ropetrack-dev RENAME copyright
        COMPONENT dev)

# --- the .deb ------------------------------------------------------------------------------------
# Built from this tree's install rules, so the tree's prefix must be /usr (the release preset's):
# the units' ExecStart and the wrapper's jar paths are written at configure time.
set(ROPETRACK_PACKAGE_MAINTAINER "the ropetrack authors <ropetrack@localhost>" CACHE STRING
    "Maintainer: field of the .deb")
configure_file(debian/conffiles.in ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles @ONLY)
file(COPY debian/postinst debian/prerm debian/postrm DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/debian
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm)

# Two packages from the install components: `ropetrack` (runtime: everything but) and
# `ropetrack-dev` (dev: the C++ headers of the LCM types, their .pc and CMake package), so that a
# C++ client gets liblcm-dev, which the .pc requires, and the daemon's machine does not.
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_PACKAGE_NAME ropetrack)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME ropetrack)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME ropetrack-dev)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "the ropetrack authors")
set(CPACK_PACKAGE_CONTACT "${ROPETRACK_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${ROPETRACK_PACKAGE_MAINTAINER}")
# Each package's Description is its own synopsis line then its text. CPACK_PACKAGE_DESCRIPTION_SUMMARY
# stays CPack's default: CPackDeb would put it, when set, before every component's synopsis.
set(ropetrack_synopsis "real-time rope state estimation from an RGB-D camera, over LCM")
set(CPACK_PACKAGE_DESCRIPTION
"ropetrack estimates the state of a rope or cable in real time from an RGB-D camera
(Kinect v1 and v2, PrimeSense Carmine, Asus Xtion, OpenNI2 recordings) and publishes it as LCM
messages: colour segmentation, point-cloud recovery under occlusion, SPR registration, spline and
Ceres inextensibility, and a Bullet rope driven by feedback linearization.
It installs the systemd service ropetrackd, the tool ropetrack, udev rules for the cameras
(group plugdev), the LCM types for Python and Java (for C++: ropetrack-dev), and ropetrack-spy, lcm-spy with
views of the rope and the point cloud.")
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "${ropetrack_synopsis}\n${CPACK_PACKAGE_DESCRIPTION}")
set(CPACK_DEBIAN_DEV_DESCRIPTION "C++ headers of ropetrack's LCM message types
The C++ headers lcm-gen makes from ropetrack's message types (rope_state_t, point_cloud_t,
tracker_status_t, rgbd_frame_t, camera_info_t, gripper_state_t, and the bot_core types they
nest), with a pkg-config file (ropetrack-lcmtypes) and a CMake package
(find_package(ropetrack-lcmtypes), target ropetrack::lcmtypes). Header-only: a client on another
computer than the daemon needs this package and LCM, not ropetrack itself.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_ARCHITECTURE all)
# The .pc says Requires: lcm and the CMake package finds LCM: both from liblcm-dev.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "liblcm-dev")
set(CPACK_DEBIAN_DEV_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
# Absolute destinations (/etc/ropetrack, /usr/lib/udev/rules.d, ...) go into the package too.
set(CPACK_SET_DESTDIR ON)
set(CPACK_STRIP_FILES ON)
# The shared libraries the binaries link (liblcm1, libopencv-*, libceres3, libbullet*,
# libyaml-cpp0.7, libopenni2-0, libusb-1.0-0, libfreenect0.5, ...), by dpkg-shlibdeps.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
# What the scripts and the jars need (not seen by dpkg-shlibdeps): the Python types and the Java
# jars are optional extras, so their runtimes are recommendations.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "liblcm-java, libjchart2d-java, default-jre | java11-runtime, python3, liblcm-bin")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SUGGESTS "bash-completion, ropetrack-dev")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
  ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles ${CMAKE_CURRENT_BINARY_DIR}/debian/postinst
  ${CMAKE_CURRENT_BINARY_DIR}/debian/prerm ${CMAKE_CURRENT_BINARY_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/package)
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_CURRENT_SOURCE_DIR}/cpack_project_config.cmake)
include(CPack)
