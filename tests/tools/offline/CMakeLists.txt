ropetrack_add_test(offline_tools_test SOURCES offline_test.cpp LIBS ropetrack_offline ropetrack_synthetic opencv_videoio)
target_compile_definitions(offline_tools_test PRIVATE ROPETRACK_TOOL="$<TARGET_FILE:ropetrack>")
add_dependencies(offline_tools_test ropetrack)

# The command line: bad input gives one clear line and a non-zero exit.
set(tool $<TARGET_FILE:ropetrack>)
add_test(NAME cli.play_unknown_scheme COMMAND ${tool} play --source foo:bar)
set_tests_properties(cli.play_unknown_scheme PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.play_unknown_scheme_message COMMAND ${tool} play --source foo:bar)
set_tests_properties(cli.play_unknown_scheme_message PROPERTIES PASS_REGULAR_EXPRESSION "unknown scheme 'foo'")
add_test(NAME cli.config_bad_key COMMAND ${tool} config --set tracking.nope=1)
set_tests_properties(cli.config_bad_key PROPERTIES PASS_REGULAR_EXPRESSION "tracking.nope: unknown key")
add_test(NAME cli.eval_missing_file COMMAND ${tool} eval --truth /nonexistent/gt.txt --track /nonexistent/t.txt)
set_tests_properties(cli.eval_missing_file PROPERTIES PASS_REGULAR_EXPRESSION "/nonexistent/gt.txt: cannot open track file")
add_test(NAME cli.bench_list COMMAND ${tool} bench --list)
set_tests_properties(cli.bench_list PROPERTIES PASS_REGULAR_EXPRESSION "front_end")
# A negative count is refused with the rule and the value (not CLI11's 309-digit bound of a double).
add_test(NAME cli.play_negative_max_frames COMMAND ${tool} play --source synthetic:static --max-frames -1)
set_tests_properties(cli.play_negative_max_frames PROPERTIES PASS_REGULAR_EXPRESSION "--max-frames: must be 0 or more, got -1")
add_test(NAME cli.play_negative_max_frames_short COMMAND sh -c "! ${tool} play --source synthetic:static --max-frames -1 2>&1 | grep -q '[0-9]\\{30\\}'")
ropetrack_add_test(live_view_test SOURCES live_view_test.cpp LIBS ropetrack_offline opencv_imgcodecs)
# `accuracy --family`: the frames scored, the seed range, evaluate_track's mask, the run in threads.
ropetrack_add_test(family_accuracy_test SOURCES family_accuracy_test.cpp LIBS ropetrack_offline)
# The tracker result in words.
ropetrack_add_test(track_text_test SOURCES track_text_test.cpp LIBS ropetrack_offline)
