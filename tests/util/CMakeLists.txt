amsys_add_gtest(test_util LABEL util SOURCES test_config.cpp LIBS amsys_util)
