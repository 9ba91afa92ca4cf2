# Cores of the five services, without DDS: testable in-process, wired to topics by services/*.
add_library(amsys_service_core
  src/plant_node.cpp
  src/diagnosis.cpp
  src/estimator_node.cpp
  src/health.cpp
  src/service_options.cpp)
target_include_directories(amsys_service_core PUBLIC include)
target_compile_options(amsys_service_core PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_service_core PUBLIC amsys_control amsys_model amsys_planning amsys_util)
