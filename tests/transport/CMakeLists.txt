set(transport_test_defs AMSYS_BIN_DIR="${CMAKE_BINARY_DIR}/bin" AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

amsys_add_gtest(test_transport_types LABEL transport
  SOURCES test_types.cpp LIBS amsys_transport)
target_compile_definitions(test_transport_types PRIVATE ${transport_test_defs})

# Round trips between separate processes: the in-process writer on one vendor, amsys-topic echo
# on the other. Each case has its own domain id, so ctest runs them in parallel.
amsys_add_gtest(test_transport_roundtrip LABEL transport TIMEOUT 120
  SOURCES test_roundtrip.cpp LIBS amsys_transport)
target_compile_definitions(test_transport_roundtrip PRIVATE ${transport_test_defs})
add_dependencies(test_transport_roundtrip amsys-topic)

# Timing-sensitive: run alone so the other tests do not steal the two cores.
amsys_add_gtest(test_transport_events LABEL transport SERIAL TIMEOUT 120
  SOURCES test_events.cpp LIBS amsys_transport)
target_compile_definitions(test_transport_events PRIVATE ${transport_test_defs})
add_dependencies(test_transport_events amsys-topic)

amsys_add_gtest(test_transport_network LABEL transport SERIAL TIMEOUT 120
  SOURCES test_network.cpp LIBS amsys_transport)
target_compile_definitions(test_transport_network PRIVATE ${transport_test_defs})
add_dependencies(test_transport_network amsys-topic amsys-latency amsys-plant amsys-controller)

# The check of received datagrams in front of Fast DDS, and a participant that receives bad ones.
amsys_add_gtest(test_transport_rtps_guard LABEL transport
  SOURCES test_rtps_guard.cpp LIBS amsys_transport)
target_compile_definitions(test_transport_rtps_guard PRIVATE ${transport_test_defs})
