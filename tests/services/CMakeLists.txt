# Tests of issue 5 (services, fault CLI, recorder, launcher): label `services`. Real processes on
# loopback; each test owns its DDS domain ids (documented at the top of each file).

# --- amsys-fault, amsys-record and deploy/launch.sh (domains 216-231) ---
set(services_tools_test_defs AMSYS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET amsys-fault)
  amsys_add_gtest(test_fault_cli LABEL services TIMEOUT 60
    SOURCES test_fault_cli.cpp LIBS amsys_fault_cli amsys_transport)
  target_compile_definitions(test_fault_cli PRIVATE ${services_tools_test_defs})
  add_dependencies(test_fault_cli amsys-fault)
endif()
if(TARGET amsys-record)
  amsys_add_gtest(test_record LABEL services TIMEOUT 60
    SOURCES test_record.cpp LIBS amsys_record)
  target_compile_definitions(test_record PRIVATE ${services_tools_test_defs})
  add_dependencies(test_record amsys-record)
endif()
if(TARGET amsys-record AND TARGET amsys-topic)
  amsys_add_gtest(test_launcher LABEL services TIMEOUT 90 SOURCES test_launcher.cpp)
  target_compile_definitions(test_launcher PRIVATE ${services_tools_test_defs})
  add_dependencies(test_launcher amsys-record amsys-topic)
endif()
# --- end of amsys-fault, amsys-record and the launcher (domains 216-231) ---

# --- the five services over DDS (domains 200-215) ---
set(services_system_defs AMSYS_BIN_DIR="${CMAKE_BINARY_DIR}/bin" AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The lockstep paper runs (about a minute each) are paced by the loop's own messages, not by the
# clock, so they share the cores with other tests: they start first and run beside the rest.
amsys_add_gtest(test_services_distributed LABEL services TIMEOUT 400 COST 1000
  SOURCES test_distributed.cpp LIBS amsys_transport nlohmann_json::nlohmann_json)
target_compile_definitions(test_services_distributed PRIVATE ${services_system_defs})
add_dependencies(test_services_distributed amsys-plant amsys-estimator amsys-planner
  amsys-controller amsys-supervisor amsys-sim amsys-record)

# DDS-free service cores (common/runtime): in-process closed loops, no DDS, no processes.
if(TARGET amsys_runtime AND TARGET amsys_sim
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_core_plant_node.cpp
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_core_diagnosis.cpp)
  set(services_core_test_defs AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  amsys_add_gtest(test_core_plant_node LABEL services TIMEOUT 120
    SOURCES test_core_plant_node.cpp LIBS amsys_runtime)
  target_compile_definitions(test_core_plant_node PRIVATE ${services_core_test_defs})
  amsys_add_gtest(test_core_diagnosis LABEL services TIMEOUT 120
    SOURCES test_core_diagnosis.cpp LIBS amsys_runtime amsys_sim)
  target_compile_definitions(test_core_diagnosis PRIVATE ${services_core_test_defs})
endif()
if(TARGET amsys_runtime AND TARGET amsys_sim
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_core_estimator_node.cpp)
  amsys_add_gtest(test_core_estimator_node LABEL services TIMEOUT 120
    SOURCES test_core_estimator_node.cpp LIBS amsys_runtime amsys_sim)
  target_compile_definitions(test_core_estimator_node PRIVATE
    AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
amsys_add_gtest(test_core_plant_loop LABEL services TIMEOUT 60
  SOURCES test_core_plant_loop.cpp LIBS amsys_runtime)
amsys_add_gtest(test_core_convert LABEL services TIMEOUT 60
  SOURCES test_core_convert.cpp LIBS amsys_runtime)
target_compile_definitions(test_core_convert PRIVATE AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET amsys_runtime AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_core_health.cpp)
  amsys_add_gtest(test_core_health LABEL services TIMEOUT 60
    SOURCES test_core_health.cpp LIBS amsys_runtime)
endif()
# --- end of the DDS-free service cores ---
amsys_add_gtest(test_services_realtime LABEL services SERIAL TIMEOUT 120
  SOURCES test_realtime.cpp LIBS amsys_transport amsys_sim_signals)
target_compile_definitions(test_services_realtime PRIVATE ${services_system_defs})
add_dependencies(test_services_realtime amsys-plant amsys-estimator amsys-planner
  amsys-controller amsys-supervisor amsys-fault)
