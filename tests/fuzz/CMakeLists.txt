# Fuzz targets of every parser of outside input (docs/reliability.md). One <name>_fuzz.cpp each
# with LLVMFuzzerTestOneInput; seeds in corpus/<name>/, fixed crash inputs in regressions/<name>/.
# - Normal builds: each target is linked with replay_main.cpp and registered as a test that runs
#   every seed and every regression input (so a crash fixed once stays fixed).
# - ROPETRACK_FUZZ=ON (preset `fuzz`, clang): real libFuzzer binaries; scripts/fuzz.sh runs them.
set(fuzz_targets lcm_frame lcmlog tum point_file text_track gripper_file config tracker)
set(fuzz_libs_lcm_frame ropetrack_wire)
set(fuzz_libs_lcmlog ropetrack_driver ropetrack_wire)
set(fuzz_libs_tum ropetrack_driver)
set(fuzz_libs_point_file ropetrack_formats)
set(fuzz_libs_text_track ropetrack_formats)
set(fuzz_libs_gripper_file ropetrack_formats)
set(fuzz_libs_config ropetrack_config)
set(fuzz_libs_tracker ropetrack_estimator)

foreach(name ${fuzz_targets})
  set(target ${name}_fuzz)
  if(ROPETRACK_FUZZ)
    add_executable(${target} ${name}_fuzz.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${name}_fuzz.cpp replay_main.cpp)
    add_test(NAME fuzz_replay_${name}
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 120 LABELS reliability)
  endif()
  target_link_libraries(${target} PRIVATE ${fuzz_libs_${name}})
  ropetrack_warnings(${target})
endforeach()
