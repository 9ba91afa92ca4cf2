amsys_add_gtest(test_util LABEL util SOURCES test_config.cpp LIBS amsys_util)
# shipped_file() looks in the checkout the library was built from: the test compares with it.
target_compile_definitions(test_util PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
