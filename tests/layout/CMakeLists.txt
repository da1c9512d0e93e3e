# The layering of docs/design.md "Layout": no library includes a header of a library above it,
# and no CMake file globs or guards on what exists.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layout.libraries_depend_only_downward
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(layout.libraries_depend_only_downward PROPERTIES LABELS layout)

# ropetrackd links neither the offline tools (evaluation, overlay, playback, soak) nor the
# synthetic renderer (a plugin module, loaded only when a `synthetic:` source is opened).
add_test(NAME layout.ropetrackd_links_no_offline_code
         COMMAND sh -c "! nm -C $<TARGET_FILE:ropetrackd> | grep -E 'tools::(evaluate|draw_overlay|run_playback|run_soak|PlaybackSummary)|synthetic::Scene'")
set_tests_properties(layout.ropetrackd_links_no_offline_code PROPERTIES LABELS layout)
