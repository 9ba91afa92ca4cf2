# Tests of the model library (issue "Model"); every one carries the ctest label `model`.
amsys_add_gtest(test_model_params LABEL model SOURCES test_params.cpp LIBS amsys_model
  TIMEOUT 60)
target_compile_definitions(test_model_params PRIVATE
  AMSYS_VEHICLE_YAML="${PROJECT_SOURCE_DIR}/deploy/config/vehicle.yaml")
amsys_add_gtest(test_model_kinematics LABEL model SOURCES test_kinematics.cpp LIBS amsys_model
  TIMEOUT 60)
amsys_add_gtest(test_model_dynamics LABEL model SOURCES test_dynamics.cpp LIBS amsys_model
  TIMEOUT 120)
amsys_add_gtest(test_model_plant LABEL model SOURCES test_plant.cpp LIBS amsys_model
  TIMEOUT 120)
amsys_add_gtest(test_model_unmodelled LABEL model SOURCES test_unmodelled.cpp LIBS amsys_model
  TIMEOUT 60)
amsys_add_gtest(test_model_no_allocation LABEL model SOURCES test_no_allocation.cpp
  LIBS amsys_model TIMEOUT 60)
amsys_add_gtest(test_model_tool LABEL model TOOL SOURCES test_model_tool.cpp
  LIBS amsys_model nlohmann_json::nlohmann_json TIMEOUT 60)
add_dependencies(test_model_tool amsys-model)
target_compile_definitions(test_model_tool PRIVATE
  AMSYS_MODEL_EXE="$<TARGET_FILE:amsys-model>"
  AMSYS_VEHICLE_YAML="${PROJECT_SOURCE_DIR}/deploy/config/vehicle.yaml")
