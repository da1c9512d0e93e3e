# LCM message types, generated at build time for C++ (header-only), Python and Java (a jar that
# lets lcm-spy decode every channel), and the wire library: every conversion between the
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
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_point_cloud_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_rgbd_frame_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_rope_state_t.lcm
  ${CMAKE_CURRENT_SOURCE_DIR}/ropetrack_tracker_status_t.lcm)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(hpp_outputs "")
set(py_outputs "")
set(java_outputs "")
foreach(file ${ROPETRACK_LCM_FILES})
  get_filename_component(base ${file} NAME_WE)        # e.g. bot_core_image_t
  string(REGEX MATCH "^(bot_core|ropetrack)_" pkg_prefix ${base})
  string(REGEX REPLACE "_$" "" pkg ${pkg_prefix})
  string(REGEX REPLACE "^${pkg_prefix}" "" type ${base})
  list(APPEND hpp_outputs ${gen}/cpp/${pkg}/${type}.hpp)
  list(APPEND py_outputs ${gen}/python/${pkg}/${type}.py)
  list(APPEND java_outputs ${gen}/java/${pkg}/${type}.java)
endforeach()

add_custom_command(
  OUTPUT ${hpp_outputs} ${py_outputs} ${java_outputs}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${gen}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/cpp ${gen}/python ${gen}/java
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${gen}/cpp --python --ppath ${gen}/python
          --java --jpath ${gen}/java ${ROPETRACK_LCM_FILES}
  DEPENDS ${ROPETRACK_LCM_FILES}
  COMMENT "lcm-gen: C++, Python and Java types"
  VERBATIM)

set(ROPETRACK_TYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/ropetrack_lcmtypes.jar CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${ROPETRACK_TYPES_JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/classes
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/classes
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -source 11 -target 11 -cp ${LCM_JAR}
          -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${java_outputs}
  COMMAND ${Java_JAR_EXECUTABLE} cf ${ROPETRACK_TYPES_JAR} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
  DEPENDS ${java_outputs}
  COMMENT "javac + jar: ropetrack_lcmtypes.jar"
  VERBATIM)

add_custom_target(ropetrack_lcmtypes_gen ALL DEPENDS ${hpp_outputs} ${py_outputs} ${ROPETRACK_TYPES_JAR})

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
install(FILES ${ROPETRACK_TYPES_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
install(DIRECTORY ${gen}/cpp/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ropetrack/lcmtypes)

add_library(ropetrack_wire src/codec.cpp src/lcm_log.cpp)
add_library(ropetrack::wire ALIAS ropetrack_wire)
target_include_directories(ropetrack_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_wire PUBLIC ropetrack_lcmtypes ropetrack_estimator_core PRIVATE opencv_imgcodecs opencv_imgproc)
ropetrack_warnings(ropetrack_wire)
