add_executable(amsys-planner main.cpp)
target_compile_options(amsys-planner PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-planner PRIVATE amsys_runtime amsys_transport)
