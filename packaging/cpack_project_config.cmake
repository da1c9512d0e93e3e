# Read by cpack (CPACK_PROJECT_CONFIG_FILE) before it builds a package: a .deb of a tree configured
# for another prefix than /usr would install units whose ExecStart names /usr/local/sbin, and
# Debian packages never install into /usr/local.
if(CPACK_GENERATOR STREQUAL "DEB" AND NOT CPACK_PACKAGING_INSTALL_PREFIX STREQUAL "/usr")
  message(FATAL_ERROR
    "ropetrack: the .deb needs a build tree configured with CMAKE_INSTALL_PREFIX=/usr (this one has "
    "'${CPACK_PACKAGING_INSTALL_PREFIX}'): `cmake --preset release` sets it, or -DCMAKE_INSTALL_PREFIX=/usr.")
endif()
