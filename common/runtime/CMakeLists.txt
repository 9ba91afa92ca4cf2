# The nodes of the five services, without DDS: each service's behaviour at message level (what it
# does with each sample it takes, what it publishes), the one conversion between messages and core
# types, and the service flags. services/* wire them to topics; amsys-sim (common/sim) connects
# them in process.
add_library(amsys_runtime
  src/convert.cpp
  src/plant_node.cpp
  src/plant_loop.cpp
  src/loop_latency.cpp
  src/estimator_node.cpp
  src/controller_node.cpp
  src/planner_node.cpp
  src/supervisor_node.cpp
  src/diagnosis.cpp
  src/health.cpp
  src/service_options.cpp)
target_include_directories(amsys_runtime PUBLIC include)
target_compile_options(amsys_runtime PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_runtime PUBLIC amsys_messages amsys_control amsys_estimation
  amsys_model amsys_planning amsys_util nlohmann_json::nlohmann_json)
