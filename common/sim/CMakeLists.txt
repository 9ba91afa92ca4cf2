# The closed loop in one process and how a run is judged: amsys_sim_signals (the CSV signal groups
# and the metrics, shared with the recorder) and amsys_sim (the scenario runner: the runtime nodes
# connected in process). amsys-sim (tools/sim) is a thin shell over them.
add_library(amsys_sim_signals
  src/signals.cpp
  src/metrics.cpp)
target_include_directories(amsys_sim_signals PUBLIC include)
target_compile_options(amsys_sim_signals PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_sim_signals PUBLIC amsys_planning amsys_util nlohmann_json::nlohmann_json)

add_library(amsys_sim src/runner.cpp src/envelope.cpp)
target_include_directories(amsys_sim PUBLIC include)
target_compile_options(amsys_sim PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_sim PUBLIC amsys_sim_signals amsys_runtime amsys_control amsys_model)
