# Controller core: DOb inner loop, Laguerre MPC design and constrained solve (Hildreth), attitude
# reference (eq. 16), allocation (eq. 17), profiles and the Controller that runs them all per step.
# No DDS; the controller service and amsys-sim both use it.
add_library(amsys_control
  src/laguerre_mpc.cpp
  src/hildreth.cpp
  src/disturbance_observer.cpp
  src/allocation.cpp
  src/profile.cpp
  src/controller.cpp
  src/analysis.cpp)
target_include_directories(amsys_control PUBLIC include)
target_compile_options(amsys_control PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_control PUBLIC Eigen3::Eigen amsys_linalg amsys_model amsys_estimation
  amsys_util)

# amsys-design: the design of a profile as JSON (source in tools/design).
add_executable(amsys-design ${PROJECT_SOURCE_DIR}/tools/design/amsys_design.cpp)
target_compile_options(amsys-design PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-design PRIVATE amsys_control nlohmann_json::nlohmann_json)

if(AMSYS_BUILD_BENCHMARKS)
  add_executable(bench_controller bench/bench_controller.cpp)
  target_compile_options(bench_controller PRIVATE ${AMSYS_WARNINGS})
  target_link_libraries(bench_controller PRIVATE amsys_control benchmark::benchmark)
  target_compile_definitions(bench_controller PRIVATE
    AMSYS_CONTROLLER_YAML="${PROJECT_SOURCE_DIR}/deploy/config/controller.yaml")
endif()
