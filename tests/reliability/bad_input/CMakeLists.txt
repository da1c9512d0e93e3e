# The bad-input matrix: every input kind x every fault -> a clear error (naming the input and the
# fault), the right exit status of the CLI commands, no crash or hang (children with a timeout).
ropetrack_add_test(bad_input_test SOURCES bad_input_test.cpp LIBS ropetrack_app ropetrack_driver ropetrack_lcmtypes)
add_dependencies(bad_input_test ropetrack ropetrackd)
