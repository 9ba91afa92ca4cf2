# One folder per library or layer; each declares its tests with amsys_add_gtest and a ctest label.
foreach(dir util model control transport services security)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
