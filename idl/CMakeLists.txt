# Both vendors' code is generated from amsys.idl at build time; nothing generated is committed.
find_program(AMSYS_IDLC idlc REQUIRED)
find_program(AMSYS_FASTDDSGEN fastddsgen REQUIRED)
set(AMSYS_IDL ${CMAKE_CURRENT_SOURCE_DIR}/amsys.idl)

set(fast_dir ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(fast_sources ${fast_dir}/amsys.cxx ${fast_dir}/amsysPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${fast_sources} ${fast_dir}/amsys.h ${fast_dir}/amsysPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fast_dir}
  COMMAND ${AMSYS_FASTDDSGEN} -replace -d ${fast_dir} ${AMSYS_IDL} > ${fast_dir}/fastddsgen.log
  DEPENDS ${AMSYS_IDL}
  COMMENT "fastddsgen amsys.idl")
add_library(amsys_idl_fastdds STATIC ${fast_sources})
target_include_directories(amsys_idl_fastdds SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(amsys_idl_fastdds PRIVATE -w)
set_target_properties(amsys_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(amsys_idl_fastdds PUBLIC fastrtps fastcdr)

set(cyc_dir ${CMAKE_CURRENT_BINARY_DIR}/cyclonedds)
add_custom_command(
  OUTPUT ${cyc_dir}/amsys.c ${cyc_dir}/amsys.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_dir}
  COMMAND ${AMSYS_IDLC} -o ${cyc_dir} ${AMSYS_IDL}
  DEPENDS ${AMSYS_IDL}
  COMMENT "idlc amsys.idl")
add_library(amsys_idl_cyclonedds STATIC ${cyc_dir}/amsys.c)
target_include_directories(amsys_idl_cyclonedds SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(amsys_idl_cyclonedds PRIVATE -w)
set_target_properties(amsys_idl_cyclonedds PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(amsys_idl_cyclonedds PUBLIC CycloneDDS::ddsc)
