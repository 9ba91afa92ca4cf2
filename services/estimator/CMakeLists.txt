add_executable(amsys-estimator main.cpp)
target_compile_options(amsys-estimator PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-estimator PRIVATE amsys_runtime amsys_transport)
