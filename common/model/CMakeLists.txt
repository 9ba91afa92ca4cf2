# Physics of the quadrotor + 2-link arm: parameters, kinematics, dynamics, actuators, plant core.
# No DDS here; the plant service wraps PlantCore.
add_library(amsys_model
  src/params.cpp
  src/kinematics.cpp)
target_include_directories(amsys_model PUBLIC include)
target_compile_options(amsys_model PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_model PUBLIC Eigen3::Eigen amsys_util)
