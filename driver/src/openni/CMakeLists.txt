# OpenNI2 sources (openni:, oni:), .oni recording, and libusb camera enumeration / hot-plug.
# An include() fragment read by driver/CMakeLists.txt before ropetrack_driver is created.
pkg_check_modules(ROPETRACK_OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
pkg_check_modules(ROPETRACK_LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
list(APPEND ROPETRACK_DRIVER_EXTRA_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/openni_device.cpp
  ${CMAKE_CURRENT_LIST_DIR}/openni_source.cpp
  ${CMAKE_CURRENT_LIST_DIR}/openni_recorder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/usb_watcher.cpp)
list(APPEND ROPETRACK_DRIVER_EXTRA_LIBS PkgConfig::ROPETRACK_OPENNI2 PkgConfig::ROPETRACK_LIBUSB Threads::Threads)
