# The loop latency (docs/architecture.md, "Loop latency"): label `latency`. The computation alone
# (no DDS), then real runs over both vendors on loopback (domains 131-135), serial like the other
# realtime tests because they are timing-sensitive.
amsys_add_gtest(test_loop_latency LABEL latency TIMEOUT 60
  SOURCES test_loop_latency.cpp LIBS amsys_runtime)
set(latency_run_defs AMSYS_BIN_DIR="${CMAKE_BINARY_DIR}/bin" AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET amsys-record AND TARGET amsys-topic)
  amsys_add_gtest(test_latency_run LABEL latency SERIAL TIMEOUT 120
    SOURCES test_latency_run.cpp LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(test_latency_run PRIVATE ${latency_run_defs})
  add_dependencies(test_latency_run amsys-plant amsys-estimator amsys-planner amsys-controller
    amsys-supervisor amsys-record amsys-topic)
endif()
if(TARGET amsys-latency)
  amsys_add_gtest(test_latency_loop LABEL latency SERIAL TIMEOUT 120
    SOURCES test_latency_loop.cpp LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(test_latency_loop PRIVATE ${latency_run_defs})
  add_dependencies(test_latency_loop amsys-latency amsys-plant amsys-estimator amsys-planner
    amsys-controller amsys-supervisor)
endif()
