# The `synthetic:SCENE` camera as a plugin module, loaded by the driver at run time (see
# driver/src/plugins.cpp): the renderer is linked into this module only, so ropetrackd carries
# none of it. Installed to lib/ropetrack/; in the build tree it sits in build/<preset>/lib/ropetrack/.
add_library(ropetrack_synthetic_camera MODULE src/synthetic_camera.cpp)
target_include_directories(ropetrack_synthetic_camera PRIVATE ${PROJECT_SOURCE_DIR}/driver/include)
target_link_libraries(ropetrack_synthetic_camera PRIVATE ropetrack_synthetic ropetrack_estimator_core)
set_target_properties(ropetrack_synthetic_camera PROPERTIES
  PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/ropetrack
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# The static project libraries inside stay private to the module (no clash with the host's copies).
target_link_options(ropetrack_synthetic_camera PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic -Wl,--no-undefined)
ropetrack_warnings(ropetrack_synthetic_camera)
install(TARGETS ropetrack_synthetic_camera LIBRARY DESTINATION lib/ropetrack)
