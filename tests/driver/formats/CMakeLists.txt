ropetrack_add_test(formats_test SOURCES text_track_test.cpp point_file_test.cpp image_header_test.cpp formats_grippers_test.cpp
                   LIBS ropetrack_formats)
