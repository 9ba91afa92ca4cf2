# amsys-record: one CSV per topic, and the amsys-sim layout rebuilt from the topics (the same
# signal-group writer and metrics as amsys-sim, from amsys_sim_signals) for amsys-report.
add_library(amsys_record src/sim_layout.cpp src/recorder.cpp)
target_include_directories(amsys_record PUBLIC include)
target_compile_options(amsys_record PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys_record PUBLIC amsys_sim_signals amsys_runtime amsys_model amsys_planning amsys_transport
  amsys_util)

add_executable(amsys-record src/main.cpp)
target_compile_options(amsys-record PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-record PRIVATE amsys_record)
