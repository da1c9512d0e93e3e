# File formats shared by the tools, the synthetic scenes and the sources.
set(ROPETRACK_IO_SOURCES src/text_track.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/point_file.cpp)  # xyz / PLY / PCD readers (register)
  list(APPEND ROPETRACK_IO_SOURCES src/point_file.cpp)
endif()
add_library(ropetrack_io ${ROPETRACK_IO_SOURCES})
add_library(ropetrack::io ALIAS ropetrack_io)
target_include_directories(ropetrack_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_io PUBLIC ropetrack_estimator_core)
ropetrack_warnings(ropetrack_io)

# The OpenNI2 / libusb device code lives in its own folder (own CMakeLists.txt); it adds its sources
# to ropetrack_driver through ROPETRACK_DRIVER_EXTRA_SOURCES / _LIBS when present.
set(ROPETRACK_DRIVER_EXTRA_SOURCES "")
set(ROPETRACK_DRIVER_EXTRA_LIBS "")
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/openni/CMakeLists.txt)
  include(${CMAKE_CURRENT_SOURCE_DIR}/src/openni/CMakeLists.txt)
endif()

# Kinect v1 through libfreenect (the `freenect` source), its depth model and fakenect dumps.
pkg_check_modules(ROPETRACK_LIBFREENECT REQUIRED IMPORTED_TARGET libfreenect)
list(APPEND ROPETRACK_DRIVER_EXTRA_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/freenect/freenect_source.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/freenect/kinect_depth_model.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/freenect/fakenect_dump.cpp)
list(APPEND ROPETRACK_DRIVER_EXTRA_LIBS PkgConfig::ROPETRACK_LIBFREENECT)

file(GLOB ROPETRACK_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER ROPETRACK_DRIVER_SOURCES EXCLUDE REGEX "/(text_track|point_file)\\.cpp$")
add_library(ropetrack_driver ${ROPETRACK_DRIVER_SOURCES} ${ROPETRACK_DRIVER_EXTRA_SOURCES})
add_library(ropetrack::driver ALIAS ropetrack_driver)
target_include_directories(ropetrack_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_driver PUBLIC ropetrack_estimator_core ropetrack_io ropetrack_lcmtypes
  PRIVATE ropetrack_synth yaml-cpp ${ROPETRACK_DRIVER_EXTRA_LIBS} ${CMAKE_DL_LIBS})
ropetrack_warnings(ropetrack_driver)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/virtual_kinect/CMakeLists.txt)
  add_subdirectory(virtual_kinect)
endif()
