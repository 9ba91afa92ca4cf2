# Tests of issue 4 (label control). Each part appends its own amsys_add_gtest lines.

# Planner core and scenario files (common/planning).
amsys_add_gtest(test_planning LABEL control
  SOURCES test_planning_kinematics.cpp test_planning_quintic.cpp test_planning_scenario.cpp
  LIBS amsys_planning $<$<TARGET_EXISTS:amsys_model>:amsys_model>)
target_compile_definitions(test_planning PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  $<$<TARGET_EXISTS:amsys_model>:AMSYS_HAVE_MODEL>)

# Controller core and estimators (common/control, common/estimation).
amsys_add_gtest(test_control_core LABEL control
  SOURCES test_control_laguerre.cpp test_control_hildreth.cpp test_control_dob.cpp test_linalg.cpp
  LIBS amsys_control TIMEOUT 120)
amsys_add_gtest(test_estimation LABEL control
  SOURCES test_estimation_estimators.cpp LIBS amsys_estimation TIMEOUT 60)
amsys_add_gtest(test_control_controller LABEL control
  SOURCES test_control_controller.cpp LIBS amsys_control TIMEOUT 120)
target_compile_definitions(test_control_controller PRIVATE
  AMSYS_CONTROLLER_YAML="${PROJECT_SOURCE_DIR}/deploy/config/controller.yaml")
amsys_add_gtest(test_control_no_allocation LABEL control
  SOURCES test_control_no_allocation.cpp LIBS amsys_control TIMEOUT 60)
target_compile_definitions(test_control_no_allocation PRIVATE
  AMSYS_CONTROLLER_YAML="${PROJECT_SOURCE_DIR}/deploy/config/controller.yaml")
amsys_add_gtest(test_control_design_tool LABEL control TOOL
  SOURCES test_control_design_tool.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 60)
target_compile_definitions(test_control_design_tool PRIVATE
  AMSYS_DESIGN_BINARY="$<TARGET_FILE:amsys-design>"
  AMSYS_CONTROLLER_YAML="${PROJECT_SOURCE_DIR}/deploy/config/controller.yaml")
add_dependencies(test_control_design_tool amsys-design)

# amsys-sim's CSV layout, CSV writer and metrics (tools/sim, common/util/csv).
amsys_add_gtest(test_sim_signals LABEL control SOURCES test_sim_signals.cpp
  LIBS amsys_sim_signals TIMEOUT 60)
amsys_add_gtest(test_sim_report LABEL control TOOL SOURCES test_sim_report.cpp
  LIBS amsys_sim_signals TIMEOUT 120)
target_compile_definitions(test_sim_report PRIVATE AMSYS_REPORT="${CMAKE_BINARY_DIR}/bin/amsys-report")

# Closed loop through the scenario runner, and amsys-sim as a program (need controller + plant).
if(TARGET amsys_sim)
  amsys_add_gtest(test_sim_closed_loop LABEL control SOURCES test_sim_closed_loop.cpp
    LIBS amsys_sim TIMEOUT 300)
  target_compile_definitions(test_sim_closed_loop PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  amsys_add_gtest(test_sim_tool LABEL control TOOL SOURCES test_sim_tool.cpp TIMEOUT 300)
  target_compile_definitions(test_sim_tool PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AMSYS_SIM_BINARY="$<TARGET_FILE:amsys-sim>")
  add_dependencies(test_sim_tool amsys-sim)
endif()

# The plant's own vehicle and unmodelled dynamics reach the plant only (common/runtime, sim).
if(TARGET amsys_sim)
  amsys_add_gtest(test_plant_mismatch LABEL control SOURCES test_plant_mismatch.cpp
    LIBS amsys_sim TIMEOUT 120)
  target_compile_definitions(test_plant_mismatch PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The fault envelope (common/sim/envelope) and amsys-envelope.
if(TARGET amsys_sim)
  amsys_add_gtest(test_envelope LABEL control SOURCES test_envelope.cpp LIBS amsys_sim TIMEOUT 300)
  target_compile_definitions(test_envelope PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(TARGET amsys-envelope)
  amsys_add_gtest(test_envelope_tool LABEL control TOOL SOURCES test_envelope_tool.cpp
    LIBS nlohmann_json::nlohmann_json TIMEOUT 300)
  target_compile_definitions(test_envelope_tool PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AMSYS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    AMSYS_ENVELOPE="$<TARGET_FILE:amsys-envelope>")
  add_dependencies(test_envelope_tool amsys-envelope)
endif()
amsys_add_gtest(test_control_margins LABEL control SOURCES test_control_margins.cpp
  LIBS amsys_control TIMEOUT 60)

# The robust profile: lag and delay in the design (docs/control.md §10), its closed loop under
# rotor lag and loop delay, and the margins with a lag and a delay.
if(TARGET amsys_sim)
  amsys_add_gtest(test_control_robust LABEL control SOURCES test_control_robust.cpp
    LIBS amsys_sim TIMEOUT 120)
  target_compile_definitions(test_control_robust PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Past the feasibility boundary, degrade instead of diverging (docs/control.md §9.5): the
# allocation that gives up heading first, a rotor loss past the boundary through the real closed
# loop with it on and off, and the paper scenario unchanged by it.
if(TARGET amsys_sim)
  amsys_add_gtest(test_control_degrade LABEL control SOURCES test_control_degrade.cpp
    LIBS amsys_sim TIMEOUT 120)
  target_compile_definitions(test_control_degrade PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# tools/bench/tune_robust.py (the search of docs/control.md §10.4) at a CI size.
if(TARGET amsys-sim AND TARGET amsys-design AND NOT AMSYS_SANITIZE)  # a tool test, as TOOL
  add_test(NAME TuneRobust.SearchesFliesItsGoalsAndRefusesBadInput
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_robust.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(TuneRobust.SearchesFliesItsGoalsAndRefusesBadInput PROPERTIES
    LABELS control TIMEOUT 120)
endif()
