# Physics of the quadrotor + 2-link arm: parameters, kinematics, dynamics, actuators, faults,
# sensors and the plant core. No DDS here; the plant service wraps PlantCore.
add_library(amsys_model
  src/params.cpp
  src/kinematics.cpp
  src/actuators.cpp
  src/faults.cpp
  src/dynamics.cpp
  src/sensors.cpp
  src/plant.cpp)
target_include_directories(amsys_model PUBLIC include)
target_compile_options(amsys_model PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_model PUBLIC Eigen3::Eigen amsys_util)
