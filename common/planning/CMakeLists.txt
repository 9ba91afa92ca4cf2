# Planner core: point-to-point IK and quintic segments (docs/control.md §2.7), trajectories of timed
# goals, and the scenario file format. No DDS; the planner service and amsys-sim both use it.
add_library(amsys_planning
  src/kinematics.cpp
  src/quintic.cpp
  src/trajectory.cpp
  src/planner.cpp
  src/scenario.cpp)
target_include_directories(amsys_planning PUBLIC include)
target_compile_options(amsys_planning PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_planning PUBLIC Eigen3::Eigen amsys_util)
