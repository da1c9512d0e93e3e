# LCM message types, generated at build time for C++ (header-only), Python and Java (a jar that
# lets lcm-spy decode every channel, with lcm-spy plugins that draw the rope and the cloud), the
# pkg-config and CMake package files for C++ consumers, ropetrack-spy, and the wire library: every conversion between the
# estimator's values and the messages, bounded decoding, the LCM log reader and writer, channels.
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
# The lcm-gen of the LCM we link (a PyPI `lcm` wheel on PATH brings another version's lcm-gen,
# whose C++ does not compile against Debian's 1.3 headers).
pkg_get_variable(LCM_PREFIX lcm prefix)
find_program(LCM_GEN lcm-gen HINTS ${LCM_PREFIX}/bin NO_DEFAULT_PATH)
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(Java 11 COMPONENTS Development REQUIRED)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java REQUIRED)

set(ROPETRACK_LCM_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/bot_core_image_metadata_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/bot_core_image_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_camera_info_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_gripper_state_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_point_cloud_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_rgbd_frame_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_rope_state_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_tracker_status_t.lcm)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
# Python: lcm-gen writes packages `ropetrack` and `bot_core` into python-lcmgen/; the tree that is
# used (PYTHONPATH=gen/python) and installed has `ropetrack` only, with our bot_core copies inside
# it as ropetrack/_bot_core_compat/bot_core, put on sys.path (at its end) by ropetrack/__init__.py
# only when no other `bot_core` (libbot2's) is importable. No top-level bot_core that could shadow
# libbot2's (lcmtypes/python_package.cmake).
set(hpp_outputs "")
set(py_outputs ${gen}/python/ropetrack/__init__.py ${gen}/python/ropetrack/_bot_core_compat/bot_core/__init__.py)
set(java_outputs "")
set(java_bot_core_outputs "")
foreach(file ${ROPETRACK_LCM_FILES})
  get_filename_component(base ${file} NAME_WE)        # e.g. bot_core_image_t
  string(REGEX MATCH "^(bot_core|ropetrack)_" pkg_prefix ${base})
  string(REGEX REPLACE "_$" "" pkg ${pkg_prefix})
  string(REGEX REPLACE "^${pkg_prefix}" "" type ${base})
  list(APPEND hpp_outputs ${gen}/cpp/${pkg}/${type}.hpp)
  if(pkg STREQUAL "bot_core")
    list(APPEND py_outputs ${gen}/python/ropetrack/_bot_core_compat/bot_core/${type}.py)
    list(APPEND java_bot_core_outputs ${gen}/java/${pkg}/${type}.java)
  else()
    list(APPEND py_outputs ${gen}/python/${pkg}/${type}.py)
  endif()
  list(APPEND java_outputs ${gen}/java/${pkg}/${type}.java)
endforeach()

add_custom_command(
  OUTPUT ${hpp_outputs} ${py_outputs} ${java_outputs}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${gen}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/cpp ${gen}/python-lcmgen ${gen}/java
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${gen}/cpp --python --ppath ${gen}/python-lcmgen
          --java --jpath ${gen}/java ${ROPETRACK_LCM_FILES}
  COMMAND ${CMAKE_COMMAND} -DLCMGEN_DIR=${gen}/python-lcmgen -DOUT_DIR=${gen}/python
          -P ${CMAKE_CURRENT_SOURCE_DIR}/python_package.cmake
  DEPENDS ${ROPETRACK_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/python_package.cmake
  COMMENT "lcm-gen: C++, Python and Java types"
  VERBATIM)

# Java: two jars. ropetrack_lcmtypes.jar: the ropetrack.* types and the lcm-spy plugins
# (ropetrack.lcmspy.*, found by lcm-spy on the class path). ropetrack_bot_core_compat.jar: our
# copies of bot_core.image_t / image_metadata_t (byte-compatible with libbot2's), for class paths
# without libbot2's lcmtypes_bot2-core.jar (ropetrack-spy chooses).
set(ROPETRACK_SPY_PLUGIN_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/java/ropetrack/lcmspy/SceneView.java
  ${CMAKE_CURRENT_SOURCE_DIR}/java/ropetrack/lcmspy/ViewerAction.java
  ${CMAKE_CURRENT_SOURCE_DIR}/java/ropetrack/lcmspy/RopeStatePlugin.java
  ${CMAKE_CURRENT_SOURCE_DIR}/java/ropetrack/lcmspy/PointCloudPlugin.java
  ${CMAKE_CURRENT_SOURCE_DIR}/java/ropetrack/lcmspy/GripperStatePlugin.java)
set(ROPETRACK_TYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/ropetrack_lcmtypes.jar CACHE INTERNAL "")
set(ROPETRACK_BOT_CORE_COMPAT_JAR ${CMAKE_CURRENT_BINARY_DIR}/ropetrack_bot_core_compat.jar CACHE INTERNAL "")
set(classes ${CMAKE_CURRENT_BINARY_DIR}/classes)
add_custom_command(
  OUTPUT ${ROPETRACK_TYPES_JAR} ${ROPETRACK_BOT_CORE_COMPAT_JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${classes}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${classes}
  # lcm-gen's Java is not ours to fix: -nowarn there, all warnings as errors in the plugins.
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn --release 11 -cp ${LCM_JAR} -d ${classes} ${java_outputs}
  COMMAND ${Java_JAVAC_EXECUTABLE} -Xlint:all -Werror --release 11 -cp ${LCM_JAR}:${classes}
          -d ${classes} ${ROPETRACK_SPY_PLUGIN_SOURCES}
  COMMAND ${Java_JAR_EXECUTABLE} cf ${ROPETRACK_TYPES_JAR} -C ${classes} ropetrack
  COMMAND ${Java_JAR_EXECUTABLE} cf ${ROPETRACK_BOT_CORE_COMPAT_JAR} -C ${classes} bot_core
  DEPENDS ${java_outputs} ${ROPETRACK_SPY_PLUGIN_SOURCES}
  COMMENT "javac + jar: ropetrack_lcmtypes.jar (types, lcm-spy plugins), ropetrack_bot_core_compat.jar"
  VERBATIM)

add_custom_target(ropetrack_lcmtypes_gen ALL
  DEPENDS ${hpp_outputs} ${py_outputs} ${ROPETRACK_TYPES_JAR} ${ROPETRACK_BOT_CORE_COMPAT_JAR})

add_library(ropetrack_lcmtypes INTERFACE)
add_library(ropetrack::lcmtypes ALIAS ropetrack_lcmtypes)
add_dependencies(ropetrack_lcmtypes ropetrack_lcmtypes_gen)
# SYSTEM: warnings in generated code are not ours to fix (-Werror applies to our code only).
target_include_directories(ropetrack_lcmtypes SYSTEM INTERFACE ${gen}/cpp)
target_link_libraries(ropetrack_lcmtypes INTERFACE PkgConfig::LCM)
# GCC 12 reports lcm-gen's decode (`int64_t msg_hash; decode(&msg_hash) ...`) as maybe-uninitialized
# at the inlining site in our files even though the header is a system include; the value is
# always written before use. Only this one diagnostic is relaxed, for code that uses the types.
target_compile_options(ropetrack_lcmtypes INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

set(ROPETRACK_LCM_PYTHON_DIR ${gen}/python CACHE INTERNAL "")
install(FILES ${ROPETRACK_TYPES_JAR} ${ROPETRACK_BOT_CORE_COMPAT_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
install(DIRECTORY ${gen}/cpp/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ropetrack/lcmtypes COMPONENT dev)

# For C++ consumers of the generated headers (all three in the ropetrack-dev package): pkg-config (ropetrack-lcmtypes.pc) and a CMake
# package (find_package(ropetrack-lcmtypes) -> ropetrack::lcmtypes), both relocatable (paths
# relative to where they are installed). Header-only, so both go under share/.
set(ROPETRACK_LCMTYPES_INCLUDE_SUBDIR ropetrack/lcmtypes)
configure_file(ropetrack-lcmtypes.pc.in ${CMAKE_CURRENT_BINARY_DIR}/ropetrack-lcmtypes.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ropetrack-lcmtypes.pc DESTINATION ${CMAKE_INSTALL_DATADIR}/pkgconfig COMPONENT dev)
include(CMakePackageConfigHelpers)
configure_file(ropetrack-lcmtypesConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ropetrack-lcmtypesConfig.cmake @ONLY)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ropetrack-lcmtypesConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ropetrack-lcmtypesConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ropetrack-lcmtypesConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/ropetrack-lcmtypes COMPONENT dev)

# ropetrack-spy: lcm-spy with our jars (Debian's lcm-spy script passes -Xincgc, which Java 17
# refuses). The installed script names the installed jars; the build-tree copy the jars here.
set(ROPETRACK_SPY_LCM_JAR ${LCM_JAR})
set(ROPETRACK_SPY_JCHART2D_JAR /usr/share/java/jchart2d.jar)
set(ROPETRACK_SPY_TYPES_JAR ${CMAKE_INSTALL_FULL_DATADIR}/java/ropetrack_lcmtypes.jar)
set(ROPETRACK_SPY_COMPAT_JAR ${CMAKE_INSTALL_FULL_DATADIR}/java/ropetrack_bot_core_compat.jar)
configure_file(ropetrack-spy.in ${CMAKE_CURRENT_BINARY_DIR}/ropetrack-spy @ONLY
              FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/ropetrack-spy DESTINATION ${CMAKE_INSTALL_BINDIR})
set(ROPETRACK_SPY_TYPES_JAR ${ROPETRACK_TYPES_JAR})
set(ROPETRACK_SPY_COMPAT_JAR ${ROPETRACK_BOT_CORE_COMPAT_JAR})
set(ROPETRACK_SPY_BUILD_TREE ${CMAKE_CURRENT_BINARY_DIR}/build-tree/ropetrack-spy CACHE INTERNAL "")
configure_file(ropetrack-spy.in ${ROPETRACK_SPY_BUILD_TREE} @ONLY
              FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)

# The wire layout of every type, generated from the same .lcm files (wire_layout_gen.py):
# safe_decode's bounded walk follows it, so it cannot drift from the generated decode.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(wire_gen ${CMAKE_CURRENT_BINARY_DIR}/wire_gen)
set(ROPETRACK_WIRE_LAYOUTS ${wire_gen}/ropetrack/wire/wire_layouts.hpp)
add_custom_command(
  OUTPUT ${ROPETRACK_WIRE_LAYOUTS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${wire_gen}/ropetrack/wire
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/wire_layout_gen.py --out ${ROPETRACK_WIRE_LAYOUTS}
          ${ROPETRACK_LCM_FILES}
  DEPENDS ${ROPETRACK_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/wire_layout_gen.py
  COMMENT "wire layouts of the LCM types"
  VERBATIM)
add_library(ropetrack_wire src/codec.cpp src/lcm_log.cpp src/frame_compression.cpp ${ROPETRACK_WIRE_LAYOUTS})
add_library(ropetrack::wire ALIAS ropetrack_wire)
target_include_directories(ropetrack_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${wire_gen})
target_link_libraries(ropetrack_wire PUBLIC ropetrack_lcmtypes ropetrack_estimator_core PRIVATE opencv_imgcodecs opencv_imgproc PkgConfig::ZSTD)
ropetrack_warnings(ropetrack_wire)
