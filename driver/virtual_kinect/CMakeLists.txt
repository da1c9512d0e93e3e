# The virtual Kinect: an OpenNI2 driver plugin streaming synthetic scenes, for tests.
#
# It is built into a private OpenNI2 directory in the build tree:
#   ${ROPETRACK_OPENNI2_PRIVATE_DIR}/libOpenNI2.so.0               -> the system libOpenNI2.so.0
#   ${ROPETRACK_OPENNI2_PRIVATE_DIR}/OpenNI2/Drivers/libVirtualKinect.so.0
#   ${ROPETRACK_OPENNI2_PRIVATE_DIR}/OpenNI2/Drivers/libOniFile.so.0 -> Debian's file device (.oni)
# OpenNI2 loads drivers from <dir of libOpenNI2.so.0>/OpenNI2/Drivers/, so a process that finds
# libOpenNI2.so.0 there (LD_LIBRARY_PATH or RPATH) sees only these two drivers: no hardware
# drivers (PS1080, PSLink) and nothing installed system-wide.
pkg_check_modules(OPENNI2_VK REQUIRED IMPORTED_TARGET libopenni2)

find_library(ROPETRACK_SYSTEM_OPENNI2 NAMES libOpenNI2.so.0 OpenNI2 REQUIRED)
get_filename_component(ROPETRACK_SYSTEM_OPENNI2_REAL ${ROPETRACK_SYSTEM_OPENNI2} REALPATH)
get_filename_component(ROPETRACK_SYSTEM_OPENNI2_DIR ${ROPETRACK_SYSTEM_OPENNI2} DIRECTORY)
set(ROPETRACK_OPENNI2_PRIVATE_DIR ${CMAKE_BINARY_DIR}/openni2_private CACHE INTERNAL
    "OpenNI2 directory whose driver folder holds only the virtual Kinect and the file device")
set(vk_drivers ${ROPETRACK_OPENNI2_PRIVATE_DIR}/OpenNI2/Drivers)
file(MAKE_DIRECTORY ${vk_drivers})
file(CREATE_LINK ${ROPETRACK_SYSTEM_OPENNI2_REAL} ${ROPETRACK_OPENNI2_PRIVATE_DIR}/libOpenNI2.so.0 SYMBOLIC)
# Debian's file device (libopenni2-0 ships it beside libOpenNI2): `oni:` playback in the tests.
find_file(ROPETRACK_SYSTEM_ONIFILE libOniFile.so.0 PATHS ${ROPETRACK_SYSTEM_OPENNI2_DIR}/OpenNI2/Drivers
          NO_DEFAULT_PATH REQUIRED)
file(CREATE_LINK ${ROPETRACK_SYSTEM_ONIFILE} ${vk_drivers}/libOniFile.so.0 SYMBOLIC)

add_library(ropetrack_virtual_kinect MODULE virtual_kinect_driver.cpp)
target_link_libraries(ropetrack_virtual_kinect PRIVATE PkgConfig::OPENNI2_VK ropetrack_synthetic Threads::Threads)
# One file named exactly lib*.so.0 (what Debian's OpenNI2 looks for), no extra .so symlink.
set_target_properties(ropetrack_virtual_kinect PROPERTIES
  PREFIX "lib" OUTPUT_NAME VirtualKinect SUFFIX ".so.0"
  LIBRARY_OUTPUT_DIRECTORY ${vk_drivers}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# The static project libraries inside stay private to the plugin (no clash with the host's copies).
target_link_options(ropetrack_virtual_kinect PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic -Wl,--no-undefined)
ropetrack_warnings(ropetrack_virtual_kinect)
