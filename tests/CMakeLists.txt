find_package(Catch2 2 REQUIRED)
include(Catch)
add_library(ropetrack_test_main STATIC test_main.cpp)
target_link_libraries(ropetrack_test_main PUBLIC Catch2::Catch2)

# Each test folder owns a CMakeLists.txt; call ropetrack_add_test(NAME SOURCES... LIBS ...
# [ENVIRONMENT VAR=VALUE...]); ENVIRONMENT is set on the test's ctest entries only.
function(ropetrack_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ropetrack_test_main ${T_LIBS})
  ropetrack_warnings(${name})
  target_compile_definitions(${name} PRIVATE
    ROPETRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ROPETRACK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(T_ENVIRONMENT)
    catch_discover_tests(${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "${T_ENVIRONMENT}")
  else()
    catch_discover_tests(${name} PROPERTIES TIMEOUT 300)
  endif()
endfunction()

file(GLOB_RECURSE ROPETRACK_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${ROPETRACK_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
