# A consumer of the installed ropetrack-lcmtypes (tests/packaging: configured with
# CMAKE_PREFIX_PATH=<extracted .deb>/usr): find_package and the imported INTERFACE target.
cmake_minimum_required(VERSION 3.22)
project(ropetrack_lcmtypes_consumer LANGUAGES CXX)
find_package(ropetrack-lcmtypes 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE ropetrack::lcmtypes)
target_compile_features(consumer PRIVATE cxx_std_17)
target_compile_options(consumer PRIVATE -Wall -Wextra)
