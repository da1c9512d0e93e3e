cmake_minimum_required(VERSION 3.22)
project(ropetrack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(RopetrackWarnings)

option(ROPETRACK_BUILD_TESTS "Build the tests" ON)
# The camera SDKs, each a back end of its own (as PCL's io/ does): off, its sources say by name that
# this build lacks them, `ropetrack devices` says so, and their tests are not built.
option(ROPETRACK_WITH_OPENNI2 "OpenNI2 cameras and .oni recordings: the openni and oni: sources, record --out *.oni, the virtual Kinect test driver (libopenni2-dev)" ON)
option(ROPETRACK_WITH_FREENECT "Kinect v1 through libfreenect: the freenect source (libfreenect-dev)" ON)
option(ROPETRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(ROPETRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Fuzzing (tests/fuzz, scripts/fuzz.sh; preset `fuzz`): clang's libFuzzer with ASan+UBSan on the
# project's code; the fuzz targets themselves link -fsanitize=fuzzer (tests/fuzz/CMakeLists.txt).
option(ROPETRACK_FUZZ "Build tests/fuzz as libFuzzer binaries (clang; ASan+UBSan)" OFF)
if(ROPETRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROPETRACK_FUZZ needs clang (cmake --preset fuzz), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined
                      # the code silences some GCC-only warnings by pragma (e.g. -Wmaybe-uninitialized)
                      -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# zstd: the lossless frame compression of recordings and PREFIX_FRAME (lcmtypes/, frame_compression).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

# Two Debian packages (packaging/CMakeLists.txt): every install() rule goes into `ropetrack` unless
# it names COMPONENT dev (the C++ headers and their pkg-config and CMake files: `ropetrack-dev`).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)

# Libraries in dependency order (each depends only on those added before it): the pure estimator,
# the LCM wire, the driver (formats, synthetic scenes, sources, the virtual Kinect plugin), the
# tools (config, service, offline, commands).
add_subdirectory(estimator)
add_subdirectory(lcmtypes)
add_subdirectory(driver/formats)
add_subdirectory(driver/synthetic)
add_subdirectory(driver)
if(ROPETRACK_WITH_OPENNI2)
  add_subdirectory(driver/virtual_kinect)
endif()
add_subdirectory(driver/synthetic_camera)
add_subdirectory(tools/config)
add_subdirectory(tools/service)
add_subdirectory(tools/offline)
add_subdirectory(tools/commands)
add_subdirectory(examples)
add_subdirectory(systemd)
add_subdirectory(packaging)

if(ROPETRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
