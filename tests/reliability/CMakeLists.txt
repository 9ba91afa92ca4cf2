# Reliability outcomes (docs/reliability.md): label `reliability`. The five services in realtime
# on loopback, stalled, killed and restarted mid-flight; the recorder killed; stale commands.
# Domains 116-130. SERIAL: the realtime loop is judged on its deadlines.
if(TARGET amsys-record AND TARGET amsys_runtime)
  amsys_add_gtest(test_reliability LABEL reliability SERIAL TIMEOUT 120
    SOURCES test_reliability.cpp LIBS amsys_transport amsys_runtime amsys_sim_signals)
  target_compile_definitions(test_reliability PRIVATE AMSYS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    AMSYS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_reliability amsys-plant amsys-estimator amsys-planner amsys-controller
    amsys-supervisor amsys-record)
endif()

# tools/campaign/campaign.py: its usage rules, without running anything (--dry-run lists the runs).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  set(campaign ${PROJECT_SOURCE_DIR}/tools/campaign/campaign.py)
  set(scenario ${PROJECT_SOURCE_DIR}/tests/reliability/hover_move.yaml)
  add_test(NAME Campaign.ListsOneRunPerTargetAndAction COMMAND ${CMAKE_COMMAND} -E env
    ${Python3_EXECUTABLE} ${campaign} --scenario ${scenario} --at 3 --dry-run
    --targets controller,record --actions sigstop,restart)
  set_tests_properties(Campaign.ListsOneRunPerTargetAndAction PROPERTIES LABELS reliability
    PASS_REGULAR_EXPRESSION "controller sigstop.*controller restart.*record sigstop.*record restart")
  foreach(flag targets actions at)
    set(value nosuch)
    if(flag STREQUAL "at")
      set(value 99)
    endif()
    add_test(NAME Campaign.RefusesABad_${flag} COMMAND ${Python3_EXECUTABLE} ${campaign}
      --scenario ${scenario} --dry-run --${flag} ${value})
    set_tests_properties(Campaign.RefusesABad_${flag} PROPERTIES LABELS reliability
      PASS_REGULAR_EXPRESSION "campaign.py: error: --${flag}: ")
  endforeach()
  # The target link (network faults) needs a deployment on a bench of deploy/bench.sh.
  add_test(NAME Campaign.RefusesTheLinkOfADeploymentWithoutABench COMMAND ${Python3_EXECUTABLE}
    ${campaign} --scenario ${scenario} --at 3 --dry-run --targets link --actions cut)
  set_tests_properties(Campaign.RefusesTheLinkOfADeploymentWithoutABench PROPERTIES
    LABELS reliability PASS_REGULAR_EXPRESSION "campaign.py: error: --targets link: .*no hosts")
endif()

# tools/bench/soak.sh (30 minutes, outside CI): the files it makes and its usage, in seconds.
if(TARGET amsys-sim)
  add_test(NAME Soak.LoopedScenarioFliesAndDeploymentKeepsTwoTopics
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/reliability/soak_files.sh ${PROJECT_SOURCE_DIR}
    ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(Soak.LoopedScenarioFliesAndDeploymentKeepsTwoTopics PROPERTIES
    LABELS reliability TIMEOUT 60)
endif()
