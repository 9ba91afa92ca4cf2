# DDS Security (docs/security.md): label `security`. Keystores are made at test time into the test
# temp folder; real vendors, real processes, loopback. Domains 101-115.
set(security_test_defs AMSYS_BIN_DIR="${CMAKE_BINARY_DIR}/bin" AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
amsys_add_gtest(test_security LABEL security TIMEOUT 120
  SOURCES test_security.cpp LIBS amsys_transport nlohmann_json::nlohmann_json)
target_compile_definitions(test_security PRIVATE ${security_test_defs})
add_dependencies(test_security amsys-security amsys-topic amsys-fault amsys-plant)

# The secure loop in lockstep (a 6 s scenario with a goal, a payload and a fault) on all-fastdds,
# all-cyclonedds and mixed-vendor; started first, as the other lockstep runs are.
amsys_add_gtest(test_secure_lockstep LABEL security TIMEOUT 180 COST 500
  SOURCES test_secure_lockstep.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_secure_lockstep PRIVATE ${security_test_defs})
add_dependencies(test_secure_lockstep amsys-security amsys-plant amsys-estimator amsys-planner
  amsys-controller amsys-supervisor amsys-sim amsys-record)
