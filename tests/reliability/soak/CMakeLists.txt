# A short soak of the tracker loop (the long one is `ropetrack soak`, 100,000 frames).
ropetrack_add_test(reliability_soak_test SOURCES soak_test.cpp LIBS ropetrack_app)
