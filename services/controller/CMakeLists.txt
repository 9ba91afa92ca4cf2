add_executable(amsys-controller main.cpp)
target_compile_options(amsys-controller PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-controller PRIVATE amsys_runtime amsys_transport)
