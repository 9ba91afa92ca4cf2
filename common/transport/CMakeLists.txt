# The message types alone (plain structs, amsys/transport/messages.hpp): what the DDS-free nodes of
# common/runtime take and give, without the transport.
add_library(amsys_messages INTERFACE)
target_include_directories(amsys_messages INTERFACE include)

# Vendor-neutral transport with Fast DDS and Cyclone DDS backends. Vendor headers and generated
# code stay inside this folder's sources (and the idl/ generated libraries).
add_library(amsys_transport
  src/common.cpp
  src/topics.cpp
  src/net.cpp
  src/security.cpp
  src/rtps_guard.cpp
  src/fastdds_backend.cpp
  src/cyclonedds_backend.cpp
  src/cyclonedds_receive_check.c)
target_include_directories(amsys_transport PUBLIC include)
# Cyclone's ddsi headers need GNU C (inline asm in its atomics).
set_source_files_properties(src/cyclonedds_receive_check.c PROPERTIES COMPILE_OPTIONS "-std=gnu11")
target_compile_options(amsys_transport PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_transport
  PUBLIC amsys_util nlohmann_json::nlohmann_json
  PRIVATE amsys_idl_fastdds amsys_idl_cyclonedds OpenSSL::Crypto)
# Cyclone DDS loads its DDS Security plugins by path; Debian keeps them outside the linker's path.
find_path(AMSYS_CYCLONE_SECURITY_DIR libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
  NO_DEFAULT_PATH)
if(NOT AMSYS_CYCLONE_SECURITY_DIR)
  message(FATAL_ERROR "Cyclone DDS security plugins (libdds_security_auth.so) not found")
endif()
target_compile_definitions(amsys_transport PRIVATE
  AMSYS_CYCLONE_SECURITY_DIR="${AMSYS_CYCLONE_SECURITY_DIR}")

if(AMSYS_BUILD_BENCHMARKS)
  add_executable(bench_rtps_guard bench/bench_rtps_guard.cpp)
  target_compile_options(bench_rtps_guard PRIVATE ${AMSYS_WARNINGS})
  target_link_libraries(bench_rtps_guard PRIVATE amsys_transport benchmark::benchmark)
endif()
