add_executable(amsys-supervisor main.cpp)
target_compile_options(amsys-supervisor PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-supervisor PRIVATE amsys_runtime amsys_transport)
