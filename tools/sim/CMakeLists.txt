# amsys-sim and the library under it (amsys_sim): the scenario runner stepping plant + estimator +
# planner + controller in one process, the metrics, and the CSV layout shared with the recorder.
add_library(amsys_sim_signals
  src/signals.cpp
  src/metrics.cpp)
target_include_directories(amsys_sim_signals PUBLIC include)
target_compile_options(amsys_sim_signals PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_sim_signals PUBLIC amsys_planning amsys_util nlohmann_json::nlohmann_json)

# The runner needs the model's plant and the controller.
if(TARGET amsys_model AND TARGET amsys_control
   AND EXISTS ${PROJECT_SOURCE_DIR}/common/control/include/amsys/control/controller.hpp
   AND EXISTS ${PROJECT_SOURCE_DIR}/common/control/include/amsys/control/profile.hpp
   AND EXISTS ${PROJECT_SOURCE_DIR}/common/model/include/amsys/model/plant.hpp)
  add_library(amsys_sim src/runner.cpp)
  target_include_directories(amsys_sim PUBLIC include)
  target_compile_options(amsys_sim PRIVATE ${AMSYS_WARNINGS})
  target_link_libraries(amsys_sim PUBLIC amsys_sim_signals amsys_control amsys_model)

  add_executable(amsys-sim src/main.cpp)
  target_compile_options(amsys-sim PRIVATE ${AMSYS_WARNINGS})
  target_link_libraries(amsys-sim PRIVATE amsys_sim)
endif()
