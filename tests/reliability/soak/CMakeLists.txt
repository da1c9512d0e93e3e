# A short soak of the tracker loop (the long one is `ropetrack soak`, 100,000 frames).
ropetrack_add_test(reliability_soak_test SOURCES soak_test.cpp LIBS ropetrack_offline ropetrack_config)

# Under ASan+UBSan (preset asan): LeakSanitizer over the tracker loop of `ropetrack soak` (every
# scene in turn: background, initialisation, tracking, occlusion) — a leak or any ASan/UBSan report
# fails it at exit. Growth is reported, not checked (ASan's quarantine keeps freed memory resident).
if(ROPETRACK_SANITIZE)
  add_test(NAME soak.lsan_tracker_loop
           COMMAND $<TARGET_FILE:ropetrack> soak --frames 600 --warmup 100 --sample-every 100 --growth-limit-kb 0)
  set_tests_properties(soak.lsan_tracker_loop PROPERTIES LABELS soak TIMEOUT 900)
endif()
