add_executable(amsys-latency amsys_latency.cpp latency_loop.cpp)
target_compile_options(amsys-latency PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-latency PRIVATE amsys_runtime amsys_transport amsys_util nlohmann_json::nlohmann_json)
