# Physics of the quadrotor + 2-link arm: parameters, kinematics, dynamics, actuators, faults,
# sensors and the plant core. No DDS here; the plant service wraps PlantCore.
add_library(amsys_model
  src/params.cpp
  src/kinematics.cpp
  src/actuators.cpp
  src/faults.cpp
  src/dynamics.cpp
  src/forward_dynamics.cpp
  src/sensors.cpp
  src/plant.cpp)
target_include_directories(amsys_model PUBLIC include)
target_compile_options(amsys_model PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_model PUBLIC Eigen3::Eigen amsys_util)

# amsys-model: the inspection tool (source kept with the other tools).
add_executable(amsys-model ${PROJECT_SOURCE_DIR}/tools/model/amsys_model.cpp)
target_compile_options(amsys-model PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-model PRIVATE amsys_model amsys_util nlohmann_json::nlohmann_json)

if(AMSYS_BUILD_BENCHMARKS)
  add_executable(bench_model bench/bench_model.cpp)
  target_compile_options(bench_model PRIVATE ${AMSYS_WARNINGS})
  target_link_libraries(bench_model PRIVATE amsys_model benchmark::benchmark)
endif()
