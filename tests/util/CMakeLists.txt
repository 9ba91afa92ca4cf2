amsys_add_gtest(test_util LABEL util SOURCES test_config.cpp LIBS amsys_util)
# shipped_file() looks in the checkout the library was built from: the test compares with it.
target_compile_definitions(test_util PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The whole tree cites only the repository's own docs and the paper (docs/architecture.md,
# "Conventions"); the script skips when there is no git work tree to list the tracked files.
add_test(NAME OwnReferences.TrackedFilesCiteOnlyTheRepository
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_own_references.cmake)
set_tests_properties(OwnReferences.TrackedFilesCiteOnlyTheRepository
                     PROPERTIES LABELS util TIMEOUT 60 SKIP_REGULAR_EXPRESSION "SKIPPED: ")
