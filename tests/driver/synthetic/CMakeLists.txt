ropetrack_add_test(synth_test SOURCES synth_test.cpp LIBS ropetrack_synthetic ropetrack_formats)
# The scenes' own rope model (XPBD, independent of the tracker's Bullet chain); internal header.
ropetrack_add_test(rope_physics_test SOURCES rope_physics_test.cpp LIBS ropetrack_synthetic)
target_include_directories(rope_physics_test PRIVATE ${PROJECT_SOURCE_DIR}/driver/synthetic/src)
# The physics scenes (RopePhysics moved by hands, rendered as the scripted scenes); internal headers.
ropetrack_add_test(physics_scenes_test SOURCES physics_scenes_test.cpp LIBS ropetrack_synthetic)
target_include_directories(physics_scenes_test PRIVATE ${PROJECT_SOURCE_DIR}/driver/synthetic/src)
# The scene families drawn at random (family:NAME:SEED); internal headers, the segmentation's
# colour rule for the drawn colours.
ropetrack_add_test(family_scenes_test SOURCES family_scenes_test.cpp LIBS ropetrack_synthetic ropetrack_perception)
target_include_directories(family_scenes_test PRIVATE ${PROJECT_SOURCE_DIR}/driver/synthetic/src)
