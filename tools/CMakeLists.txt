# The `ropetrack` tool: main.cpp + one file per subcommand (src/commands/) and per benchmark
# (src/bench/), each registering itself. Libraries are linked when their part exists.
file(GLOB ROPETRACK_TOOL_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/commands/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/bench/*.cpp)
list(FILTER ROPETRACK_TOOL_SOURCES EXCLUDE REGEX "ropetrackd_main\\.cpp$")

# Shared by `ropetrack` and `ropetrackd`: config file loading, LCM publishing helpers.
file(GLOB ROPETRACK_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
set(ROPETRACK_LINK_PARTS ropetrack_estimator_core ropetrack_io ropetrack_driver ropetrack_synth
    ropetrack_perception ropetrack_registration ropetrack_simulation ropetrack_estimator
    ropetrack_lcmtypes)
set(ROPETRACK_PRESENT_PARTS "")
foreach(part ${ROPETRACK_LINK_PARTS})
  if(TARGET ${part})
    list(APPEND ROPETRACK_PRESENT_PARTS ${part})
  endif()
endforeach()

if(ROPETRACK_APP_SOURCES)
  add_library(ropetrack_app STATIC ${ROPETRACK_APP_SOURCES})
  target_include_directories(ropetrack_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(ropetrack_app PUBLIC ${ROPETRACK_PRESENT_PARTS} yaml-cpp)
  ropetrack_warnings(ropetrack_app)
  list(APPEND ROPETRACK_PRESENT_PARTS ropetrack_app)
endif()

add_executable(ropetrack ${ROPETRACK_TOOL_SOURCES})
target_include_directories(ropetrack PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ropetrack PRIVATE ${ROPETRACK_PRESENT_PARTS} CLI11::CLI11 Threads::Threads)
target_compile_definitions(ropetrack PRIVATE ROPETRACK_VERSION="${PROJECT_VERSION}")
ropetrack_warnings(ropetrack)
install(TARGETS ropetrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/ropetrackd_main.cpp)
  add_executable(ropetrackd src/ropetrackd_main.cpp)
  target_link_libraries(ropetrackd PRIVATE ${ROPETRACK_PRESENT_PARTS} CLI11::CLI11 Threads::Threads)
  target_compile_definitions(ropetrackd PRIVATE ROPETRACK_VERSION="${PROJECT_VERSION}")
  ropetrack_warnings(ropetrackd)
  install(TARGETS ropetrackd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
endif()
