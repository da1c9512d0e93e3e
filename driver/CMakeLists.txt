# The frame sources (openni, oni, freenect, lcmlog, tum; synthetic through its plugin), the
# OpenNI2 device code and the libusb camera watcher. The formats, synthetic scenes and the virtual Kinect plugin are their own
# libraries in the subfolders (added by the top-level CMakeLists.txt in dependency order).
pkg_check_modules(ROPETRACK_OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
pkg_check_modules(ROPETRACK_LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
# Kinect v1 through libfreenect (the `freenect` source), its depth model and fakenect dumps.
pkg_check_modules(ROPETRACK_LIBFREENECT REQUIRED IMPORTED_TARGET libfreenect)

add_library(ropetrack_driver
  src/frame_source.cpp
  src/camera_info.cpp
  src/device_clock.cpp
  src/reconnector.cpp
  src/usb_watcher.cpp
  src/source_factory.cpp
  src/lcmlog_source.cpp
  src/tum_source.cpp
  src/plugins.cpp
  src/openni/openni_device.cpp
  src/openni/openni_source.cpp
  src/openni/openni_recorder.cpp
  src/freenect/freenect_source.cpp
  src/freenect/kinect_depth_model.cpp
  src/freenect/fakenect_dump.cpp)
add_library(ropetrack::driver ALIAS ropetrack_driver)
target_include_directories(ropetrack_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack_driver
  PUBLIC ropetrack_estimator_core ropetrack_formats ropetrack_wire
  PRIVATE PkgConfig::ROPETRACK_OPENNI2 PkgConfig::ROPETRACK_LIBUSB PkgConfig::ROPETRACK_LIBFREENECT Threads::Threads
          ${CMAKE_DL_LIBS})
target_compile_definitions(ropetrack_driver PRIVATE
  ROPETRACK_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/lib/ropetrack")
ropetrack_warnings(ropetrack_driver)
