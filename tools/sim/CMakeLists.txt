# amsys-sim: a thin shell over amsys_sim (common/sim).
add_executable(amsys-sim src/main.cpp)
target_compile_options(amsys-sim PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-sim PRIVATE amsys_sim)
