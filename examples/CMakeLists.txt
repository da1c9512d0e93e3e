# Example clients (docs/design.md, "Grippers"): built with the project so they stay compiling; the
# Python ones (examples/python) run with build/venv/bin/python3.
add_executable(gripper_publisher cpp/gripper_publisher.cpp)
target_link_libraries(gripper_publisher PRIVATE ropetrack_lcmtypes)
ropetrack_warnings(gripper_publisher)
set_target_properties(gripper_publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples)
