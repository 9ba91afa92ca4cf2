# Tests of issue 5 (services, fault CLI, recorder, launcher): label `services`. Real processes on
# loopback; each test owns its DDS domain ids (documented at the top of each file).

# --- amsys-fault and amsys-record (domains 216-227) ---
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
# --- end of amsys-fault and amsys-record ---
