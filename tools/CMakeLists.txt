# One folder per tool; each brings its own CMakeLists.txt.
foreach(d topic latency sim report record fault envelope security)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
