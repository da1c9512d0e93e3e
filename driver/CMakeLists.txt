# The frame sources (openni, oni, freenect, lcmlog, tum; synthetic through its plugin), the
# OpenNI2 device code and the libusb camera watcher. The formats, synthetic scenes and the virtual Kinect plugin are their own
# libraries in the subfolders (added by the top-level CMakeLists.txt in dependency order).
# OpenNI2 and libfreenect are optional back ends (ROPETRACK_WITH_OPENNI2, ROPETRACK_WITH_FREENECT).
pkg_check_modules(ROPETRACK_LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_library(ropetrack_driver
  src/frame_source.cpp
  src/camera_info.cpp
  src/device_clock.cpp
  src/reconnector.cpp
  src/usb_watcher.cpp
  src/backends.cpp
  src/source_factory.cpp
  src/lcmlog_source.cpp
  src/tum_source.cpp
  src/plugins.cpp
  src/freenect/fakenect_dump.cpp
  src/freenect/kinect_depth_model.cpp)  # the dump format and depth model need no libfreenect
if(ROPETRACK_WITH_OPENNI2)
  pkg_check_modules(ROPETRACK_OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
  target_sources(ropetrack_driver PRIVATE src/openni/openni_device.cpp src/openni/openni_source.cpp
                 src/openni/openni_recorder.cpp)
  target_link_libraries(ropetrack_driver PRIVATE PkgConfig::ROPETRACK_OPENNI2)
endif()
if(ROPETRACK_WITH_FREENECT)
  # Kinect v1 through libfreenect (the `freenect` source).
  pkg_check_modules(ROPETRACK_LIBFREENECT REQUIRED IMPORTED_TARGET libfreenect)
  target_sources(ropetrack_driver PRIVATE src/freenect/freenect_source.cpp)
  target_link_libraries(ropetrack_driver PRIVATE PkgConfig::ROPETRACK_LIBFREENECT)
endif()
# 1 or 0, for the sources, `devices`, `record` and the tests (#if ROPETRACK_WITH_OPENNI2).
target_compile_definitions(ropetrack_driver PUBLIC
  ROPETRACK_WITH_OPENNI2=$<BOOL:${ROPETRACK_WITH_OPENNI2}> ROPETRACK_WITH_FREENECT=$<BOOL:${ROPETRACK_WITH_FREENECT}>)
add_library(ropetrack::driver ALIAS ropetrack_driver)
target_include_directories(ropetrack_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_driver
  PUBLIC ropetrack_estimator_core ropetrack_formats ropetrack_wire
  PRIVATE PkgConfig::ROPETRACK_LIBUSB Threads::Threads
          ${CMAKE_DL_LIBS})
target_compile_definitions(ropetrack_driver PRIVATE
  ROPETRACK_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/lib/ropetrack")
ropetrack_warnings(ropetrack_driver)
