add_executable(amsys-plant main.cpp)
target_compile_options(amsys-plant PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-plant PRIVATE amsys_runtime amsys_transport)
