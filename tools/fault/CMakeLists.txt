# amsys-fault: the fault CLI. Argument checks and message building live in a small library so the
# tests check them in-process too.
add_library(amsys_fault_cli fault_cli.cpp)
target_include_directories(amsys_fault_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(amsys_fault_cli PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_fault_cli PUBLIC amsys_transport amsys_planning amsys_util)

add_executable(amsys-fault amsys_fault.cpp)
target_compile_options(amsys-fault PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-fault PRIVATE amsys_fault_cli amsys_transport amsys_util)
