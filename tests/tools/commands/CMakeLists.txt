# `ropetrack register` prints exactly what the library computes.
ropetrack_add_test(registration_cli_test SOURCES register_cli_test.cpp LIBS ropetrack_estimator ropetrack_formats)
add_dependencies(registration_cli_test ropetrack)
target_include_directories(registration_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/estimator/registration)
target_compile_definitions(registration_cli_test PRIVATE ROPETRACK_TOOL="$<TARGET_FILE:ropetrack>")
# `view --live`: --window without a display is refused with the reason; the log options are
# refused with --live, and the live options without it.
set(tool $<TARGET_FILE:ropetrack>)
add_test(NAME cli.view_live_window_needs_display COMMAND env -u DISPLAY ${tool} view --live --window --lcm-url memq://)
set_tests_properties(cli.view_live_window_needs_display PROPERTIES PASS_REGULAR_EXPRESSION "--window needs a display, and DISPLAY is not set")
add_test(NAME cli.view_live_refuses_log COMMAND ${tool} view --live --log x.lcmlog --lcm-url memq://)
set_tests_properties(cli.view_live_refuses_log PROPERTIES PASS_REGULAR_EXPRESSION "--log is for a recorded log, not with --live")
add_test(NAME cli.view_http_needs_live COMMAND ${tool} view --source synthetic:static --log x.lcmlog --out d --http 127.0.0.1:0)
set_tests_properties(cli.view_http_needs_live PROPERTIES PASS_REGULAR_EXPRESSION "--http goes with --live only")
add_test(NAME cli.view_needs_log_or_live COMMAND ${tool} view --source synthetic:static)
set_tests_properties(cli.view_needs_log_or_live PROPERTIES PASS_REGULAR_EXPRESSION "--log is required \\(or --live")
# The command end to end: LCM's file:// provider plays a log made by `play` as if it came from a
# daemon (no network but loopback for the HTTP server on a free port).
set(live_dir ${PROJECT_BINARY_DIR}/test-data/view_live_cli)
add_test(NAME cli.view_live_from_log COMMAND sh -c
  "rm -rf ${live_dir} && mkdir -p ${live_dir} && ${tool} play --source synthetic:static --max-frames 20 --quiet --out-log ${live_dir}/s.lcmlog >/dev/null && ${tool} view --live --lcm-url 'file://${live_dir}/s.lcmlog?speed=0' --http 127.0.0.1:0 --port-file ${live_dir}/port --max-frames 5 && grep -Eq '^[0-9]+$' ${live_dir}/port && echo port-file-ok")
set_tests_properties(cli.view_live_from_log PROPERTIES PASS_REGULAR_EXPRESSION "drew 5 frames \\(5 states.*port-file-ok")
# A corrupt event claiming 2 GB (issue 23): liblcm's file provider crashed on it; the log is read
# by the bounded reader instead, the region skipped and said, the rest drawn.
add_test(NAME cli.view_live_corrupt_log COMMAND sh -c
  "rm -rf ${live_dir}c && mkdir -p ${live_dir}c && ${tool} play --source synthetic:static --max-frames 20 --quiet --out-log ${live_dir}c/s.lcmlog >/dev/null && python3 ${CMAKE_CURRENT_SOURCE_DIR}/corrupt_lcmlog.py ${live_dir}c/s.lcmlog ${live_dir}c/bad.lcmlog && ${tool} view --live --lcm-url 'file://${live_dir}c/bad.lcmlog?speed=0' --http 127.0.0.1:0 2>&1; echo rc=$?")
set_tests_properties(cli.view_live_corrupt_log PROPERTIES PASS_REGULAR_EXPRESSION
  "1 corrupt regions of the log skipped; last: .*bad.lcmlog: byte [0-9]+: event of 2147483[0-9]+ bytes.*drew 1[0-9] frames.*rc=0")
# Scene families: `synth --family NAME --seed K` and `accuracy --family NAME --seeds A-B`. Bad
# input names the input and exits 1; a family scene's folder carries a scene.yaml that is a valid
# config (rope.radius); one still scene's accuracy row. family_check: COMMAND run by sh, passing
# when its output followed by "rc=<exit status>" matches REGEX.
function(family_check name regex command)
  add_test(NAME ${name} COMMAND sh -c "${command} 2>&1; echo rc=$?")
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}")
endfunction()
set(family_dir ${PROJECT_BINARY_DIR}/test-data/cli_family)
family_check(cli.synth_family_unknown "unknown scene family 'nope' in 'family:nope:3' \\(families: drag, pull.*rc=1"
  "${tool} synth --family nope --seed 3 ${family_dir}/x")
family_check(cli.synth_family_bad_seed "family scene 'family:drag:7x': seed '7x' is not a whole number.*rc=1"
  "${tool} synth family:drag:7x ${family_dir}/x")
family_check(cli.synth_family_two_seeds "--seed 3 differs from the seed of 'family:drag:7'.*rc=1"
  "${tool} synth family:drag:7 ${family_dir}/x --seed 3")
family_check(cli.synth_family_list "family:grasp_occluded:SEED  scene family: .*rc=0" "${tool} synth --list")
family_check(cli.synth_family_scene_yaml "wrote 12 frames of 'family:lift:2'.*scene.yaml: ok.*rc=0"
  "rm -rf ${family_dir}/s && ${tool} synth --family lift --seed 2 ${family_dir}/s --frames 12 && grep -q '^  radius: 0\\.00' ${family_dir}/s/scene.yaml && ${tool} config --check ${family_dir}/s/scene.yaml")
family_check(cli.accuracy_family_unknown "unknown scene family 'nope'.*rc=1" "${tool} accuracy --family drag,nope --seeds 1-2")
family_check(cli.accuracy_family_bad_seeds "--seeds '9-3': expected A-B.*rc=1" "${tool} accuracy --family drag --seeds 9-3")
family_check(cli.accuracy_family_needs_seeds "--family needs --seeds A-B.*rc=1" "${tool} accuracy --family drag")
family_check(cli.accuracy_family_row "\\| still \\| 4-4 \\| [0-9]+ \\|.*\\| still \\| 4 \\| 0.718 m, r 7.8 mm \\|.*rc=0"
  "${tool} accuracy --family still --seeds 4 --per-scene")
family_check(cli.play_family_source "frames: 20\nstatus: CAPTURING_BACKGROUND=10 TRACKING=10.*rc=0"
  "${tool} play --source synthetic:family:still:4 --max-frames 20 --quiet --set rope.radius=0.0078")
family_check(cli.play_family_source_unknown "source 'synthetic:family:nope:1': unknown scene family 'nope'.*rc=1"
  "${tool} play --source synthetic:family:nope:1 --max-frames 2")
# Issue 23, item 10: the smaller ones. A channel prefix is a regular expression to LCM: one with
# pattern characters is refused; --port-file is an output like the others (a FIFO refused, a file
# of /proc/self, where no temporary can be made, refused by name); "-" as an output is refused,
# not a file named "-"; a scene of more frames than an hour's is refused before it is made.
set(small_dir ${PROJECT_BINARY_DIR}/test-data/cli_small)
family_check(cli.view_live_prefix_regex "--channel-prefix = '\\.\\*': only letters, digits and '_' are allowed.*rc=1"
  "${tool} view --live --lcm-url memq:// --channel-prefix '.*'")
family_check(cli.view_live_port_file_fifo "output --port-file \\(${small_dir}/fifo\\) is a FIFO: refused.*rc=1"
  "rm -rf ${small_dir} && mkdir -p ${small_dir} && mkfifo ${small_dir}/fifo && ${tool} view --live --lcm-url memq:// --http 127.0.0.1:0 --port-file ${small_dir}/fifo")
family_check(cli.view_live_port_file_proc "/proc/self/comm: cannot open for writing.*rc=1"
  "${tool} view --live --lcm-url memq:// --http 127.0.0.1:0 --port-file /proc/self/comm")
family_check(cli.play_out_track_dash "output --out-track -: writing to standard output is not supported.*rc=1"
  "cd ${PROJECT_BINARY_DIR} && ${tool} play --source synthetic:static --max-frames 2 --out-track - && test ! -e ./-")
family_check(cli.synth_too_many_frames "100000000 frames is more than the 108000 \\(an hour at 30 Hz\\) a scene may have.*rc=1"
  "${tool} synth static ${small_dir}/big --frames 100000000")
# `record --compression lossless` (issue 26): a smaller recording whose replay tracks the rope
# exactly as the raw one does (the tracks equal line for line after their header, which names
# the file).
set(rec_dir ${PROJECT_BINARY_DIR}/test-data/record_compression)
add_test(NAME cli.record_lossless_replays_bit_for_bit COMMAND sh -c
  "rm -rf ${rec_dir} && mkdir -p ${rec_dir} && cd ${rec_dir} && for c in none lossless; do ${tool} record --source synthetic:static --frames 30 --compression $c --out $c.lcmlog >/dev/null && ${tool} play --source lcmlog:$c.lcmlog --quiet --out-track $c.txt >/dev/null || exit 1; done && tail -n +2 none.txt > a && tail -n +2 lossless.txt > b && test -s a && cmp a b && test $(stat -c %s lossless.lcmlog) -lt $(( $(stat -c %s none.lcmlog) / 2 )) && echo same-track-smaller-file")
set_tests_properties(cli.record_lossless_replays_bit_for_bit PROPERTIES PASS_REGULAR_EXPRESSION "same-track-smaller-file")
add_test(NAME cli.record_refuses_unknown_compression COMMAND ${tool} record --source synthetic:static --frames 1 --compression zip --out ${PROJECT_BINARY_DIR}/test-data/never.lcmlog)
set_tests_properties(cli.record_refuses_unknown_compression PROPERTIES WILL_FAIL FALSE PASS_REGULAR_EXPRESSION "--compression: zip not in \\{none,lossless,jpeg\\}")
# `tune-colour` (issue 26): on the red rope of `static` it proposes a range through red (hue_min
# above 160, hue_max below 15); with nothing coloured in front of the background it exits 1.
add_test(NAME cli.tune_colour_proposes_the_ropes_hue COMMAND ${tool} tune-colour --source synthetic:static --max-frames 40)
set_tests_properties(cli.tune_colour_proposes_the_ropes_hue PROPERTIES PASS_REGULAR_EXPRESSION
  "hues of the foreground \\(OpenCV hue 0..179\\): 17[0-9]..[0-9] 100 %.*# proposed, if the rope is hue .*hue_min: 1[6-7][0-9]\n    hue_max: [0-9]\n")
add_test(NAME cli.tune_colour_needs_frames_after_the_background COMMAND ${tool} tune-colour --source synthetic:static --max-frames 5)
set_tests_properties(cli.tune_colour_needs_frames_after_the_background PROPERTIES WILL_FAIL TRUE)
# `view --mask` (issue 26): the image, the HSV mask and the foreground mask of every frame, from
# the source alone; --log is refused with it, and --config/--set without it.
add_test(NAME cli.view_mask_draws_three_panels COMMAND sh -c
  "rm -rf ${rec_dir}m && ${tool} view --mask --source synthetic:static --out ${rec_dir}m && python3 -c \"import struct,sys; d=open('${rec_dir}m/000020.png','rb').read(24); w,h=struct.unpack('>II', d[16:24]); print('size', w, h)\"")
set_tests_properties(cli.view_mask_draws_three_panels PROPERTIES PASS_REGULAR_EXPRESSION "wrote 150 frames \\(image, HSV mask, foreground mask\\).*size 1920 480")
add_test(NAME cli.view_mask_refuses_log COMMAND ${tool} view --mask --source synthetic:static --log x.lcmlog --out d)
set_tests_properties(cli.view_mask_refuses_log PROPERTIES PASS_REGULAR_EXPRESSION "--mask draws the masks of --source itself: no --log")
# `eval --plot` (issue 26): a PNG of the errors over time, drawn by gnuplot; a folder that does
# not exist is refused by name.
add_test(NAME cli.eval_plot_writes_a_png COMMAND sh -c
  "rm -rf ${rec_dir}e && ${tool} synth --family cover --seed 9 ${rec_dir}e >/dev/null && ${tool} play --source tum:${rec_dir}e --quiet --out-track ${rec_dir}e/track.txt >/dev/null && ${tool} eval --truth ${rec_dir}e/groundtruth.txt --track ${rec_dir}e/track.txt --plot ${rec_dir}e/plot.png && head -c 8 ${rec_dir}e/plot.png | od -An -c | tr -d ' ' && ${tool} eval --truth ${rec_dir}e/groundtruth.txt --track ${rec_dir}e/track.txt --plot ${rec_dir}e/no/such/plot.png; echo rc=$?")
set_tests_properties(cli.eval_plot_writes_a_png PROPERTIES PASS_REGULAR_EXPRESSION
  "matched 1[0-9][0-9] frames.*211PNG.*plot.png: its folder .*no/such does not exist.*rc=1")
# Issue 26, item 8: one file mode (0644 less the umask) for every output; a run that tracked no
# frame warns that its --out-log holds no state, and `view --log` says the file is empty; a log
# of states given as a source says what it holds instead of frames, in `play` and in `view`.
set(msg_dir ${PROJECT_BINARY_DIR}/test-data/cli_messages)
family_check(cli.outputs_share_one_file_mode "644 644 644.*rc=0"
  "rm -rf ${msg_dir}m && mkdir -p ${msg_dir}m && cd ${msg_dir}m && umask 022 && ${tool} play --source synthetic:static --max-frames 12 --quiet --out-log s.lcmlog --out-track s.txt >/dev/null && ${tool} record --source synthetic:static --frames 2 --out r.lcmlog >/dev/null && stat -c %a s.lcmlog s.txt r.lcmlog | tr '\\n' ' '")
family_check(cli.play_without_state_says_the_log_is_empty
  "warning: ${msg_dir}e/e.lcmlog holds no rope state: no frame of the 3 was tracked.*e.lcmlog: is empty \\(0 bytes: an LCM log of no event\\).*rc=1"
  "rm -rf ${msg_dir}e && mkdir -p ${msg_dir}e && ${tool} play --source synthetic:static --max-frames 3 --quiet --out-log ${msg_dir}e/e.lcmlog >/dev/null && ${tool} view --source synthetic:static --log ${msg_dir}e/e.lcmlog --out ${msg_dir}e/v.mp4")
family_check(cli.state_log_as_source_says_what_it_holds
  "frames: 0: .*no camera frame on ROPETRACK_FRAME: the log holds 10 x ROPETRACK_ROPE_STATE, 10 x ROPETRACK_CLOUD \\(states, as `ropetrack play --out-log`.*view: error: lcmlog:.*no camera frame on ROPETRACK_FRAME: the log holds 10 x ROPETRACK_ROPE_STATE.*rc=1"
  "rm -rf ${msg_dir}s && mkdir -p ${msg_dir}s && cd ${msg_dir}s && ${tool} play --source synthetic:static --max-frames 20 --quiet --out-log s.lcmlog >/dev/null && (${tool} play --source lcmlog:s.lcmlog --quiet >/dev/null; ${tool} view --source lcmlog:s.lcmlog --log s.lcmlog --out v.mp4)")
# Issue 26, item 6: progress lines for play, view, export and accuracy on a terminal (script(1)
# gives them one), each redraw erasing the rest of the line (ESC [K, shown as ^[[K by cat -v), so
# "TRACKING" after "CAPTURING_BACKGROUND" leaves nothing behind; none when not on a terminal.
set(progress_dir ${PROJECT_BINARY_DIR}/test-data/cli_progress)
family_check(cli.progress_lines_on_a_terminal
  "synthetic:static: 30/30 frames \\(100 %\\), [0-9.]+ fps, ETA 0:00, TRACKING\\^\\[\\[K.*synthetic:static: 150/150 frames \\(100 %\\), [0-9.]+ fps, ETA 0:00, 20 with a state\\^\\[\\[K.*s.lcmlog: 100 % of 0.[0-9] MB, 20 states\\^\\[\\[K.*accuracy: 2/2 scenes \\(100 %\\), ETA 0:00, last family:still:[45]\\^\\[\\[K.*piped: 0 carriage returns.*rc=0"
  "rm -rf ${progress_dir} && mkdir -p ${progress_dir} && cd ${progress_dir} && script -qec '${tool} play --source synthetic:static --max-frames 30 --out-log s.lcmlog >/dev/null && ${tool} view --source synthetic:static --log s.lcmlog --out v 2>&1 >/dev/null; ${tool} export s.lcmlog --track t.txt >/dev/null && ${tool} accuracy --family still --seeds 4-5 >/dev/null' /dev/null | cat -v && printf 'piped: %s carriage returns\\n' $(${tool} play --source synthetic:static --max-frames 30 2>&1 >/dev/null | tr -cd '\\r' | wc -c)")
# `view --live --mask` (issue 26): a daemon's published frames and states (its file:// LCM log,
# frames as JPEG to keep it small) drawn with the two masks beside the overlay; --config and --set
# with --live need --mask. The masks' pixels are checked in live_view_test.
set(daemon_tool $<TARGET_FILE:ropetrackd>)
family_check(cli.view_live_mask_from_a_daemon "drew 20 frames \\(20 states, 20 clouds, 20 camera frames.*rc=0"
  "rm -rf ${live_dir}m && mkdir -p ${live_dir}m && cd ${live_dir}m && ${tool} synth static scene --frames 20 >/dev/null && echo '{}' > empty.yaml && ${daemon_tool} --config empty.yaml --source tum:scene --lcm-url \"file://${live_dir}m/bus.lcmlog?mode=w\" --publish-frames --set daemon.frame_compression=jpeg 2>/dev/null && ${tool} view --live --mask --lcm-url \"file://${live_dir}m/bus.lcmlog?speed=0\" --http 127.0.0.1:0 --set perception.segmentation.hue_min=160")
family_check(cli.view_live_set_needs_mask "--config and --set go with --mask.*rc=1"
  "${tool} view --live --lcm-url memq:// --set perception.segmentation.hue_min=100")
# Issue 27, item 4: the camera back ends are build options. `devices` names them as built or not;
# in a build without one, its sources and `record --out *.oni` are refused naming the option.
if(ROPETRACK_WITH_OPENNI2)
  set(openni_line "OpenNI2 \\(openni, oni:\\): in this build")
else()
  set(openni_line "OpenNI2 \\(openni, oni:\\): NOT in this build \\(ROPETRACK_WITH_OPENNI2=OFF\\)")
  family_check(cli.no_openni_source_is_refused_by_name
    "source 'oni:x.oni': this ropetrack was built without OpenNI2 \\(cmake -DROPETRACK_WITH_OPENNI2=ON, with libopenni2-dev\\).*rc=1"
    "${tool} play --source oni:x.oni --max-frames 1")
  family_check(cli.no_openni_record_oni_is_refused
    "--out ${msg_dir}/x.oni: a .oni recording needs OpenNI2, and this ropetrack was built without OpenNI2.*rc=1"
    "mkdir -p ${msg_dir} && ${tool} record --source openni --frames 1 --out ${msg_dir}/x.oni")
  family_check(cli.no_openni_daemon_source_is_a_config_error
    "source 'openni': this ropetrack was built without OpenNI2.*rc=78"
    "cd ${msg_dir} && echo '{}' > empty.yaml && ${daemon_tool} --config empty.yaml --source openni --lcm-url memq:// --check-config")
endif()
if(ROPETRACK_WITH_FREENECT)
  set(freenect_line "libfreenect \\(freenect\\): in this build")
else()
  set(freenect_line "libfreenect \\(freenect\\): NOT in this build \\(ROPETRACK_WITH_FREENECT=OFF\\)")
  family_check(cli.no_freenect_source_is_refused_by_name
    "source 'freenect': this ropetrack was built without libfreenect \\(cmake -DROPETRACK_WITH_FREENECT=ON, with libfreenect-dev\\).*rc=1"
    "${tool} play --source freenect --max-frames 1")
endif()
family_check(cli.devices_names_the_camera_backends "${openni_line}\n${freenect_line}\n.*rc=0" "${tool} devices")
