add_executable(amsys-topic amsys_topic.cpp)
target_compile_options(amsys-topic PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-topic PRIVATE amsys_transport amsys_util)
