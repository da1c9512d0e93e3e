ropetrack_add_test(perception_test
  SOURCES segmentation_test.cpp recovery_test.cpp downsample_test.cpp table_plane_test.cpp front_end_test.cpp
          recovery_scene_test.cpp
  LIBS ropetrack_perception ropetrack_synthetic)
