# amsys-envelope: the fault envelope sweep (common/sim/envelope) and its plot (a python3 script of
# Debian's python3-matplotlib, installed beside it as build/bin/amsys-envelope-plot).
add_executable(amsys-envelope src/main.cpp)
target_compile_options(amsys-envelope PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-envelope PRIVATE amsys_sim)
configure_file(plot_envelope.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/amsys-envelope-plot COPYONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
