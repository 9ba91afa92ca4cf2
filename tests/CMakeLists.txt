# One folder per library or layer; each declares its tests with amsys_add_gtest and a ctest label.
foreach(dir util model control transport services latency reliability security)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The two-host bench and the launcher across hosts (label deploy): shell tests, docs/benchmarks.md
# ("Build and CI") gives each one's cost.
add_subdirectory(deploy)
