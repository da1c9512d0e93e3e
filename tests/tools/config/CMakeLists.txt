ropetrack_add_test(config_test SOURCES config_test.cpp LIBS ropetrack_config)
