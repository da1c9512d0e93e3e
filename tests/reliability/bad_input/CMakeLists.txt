# The bad-input matrix: every input kind x every fault -> a clear error (naming the input and the
# fault), the right exit status of the CLI commands, no crash or hang (children with a timeout).
ropetrack_add_test(bad_input_test SOURCES bad_input_test.cpp LIBS ropetrack_offline ropetrack_service ropetrack_config ropetrack_driver ropetrack_wire)
add_dependencies(bad_input_test ropetrack ropetrackd)
