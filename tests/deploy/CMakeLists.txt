# Each test makes a bench of its own (namespaces amsysNN-vehicle / amsysNN-ground) and a DDS
# domain of its own (141-155), so none collides with another or with a user's bench; the ones
# that start realtime services run alone (RUN_SERIAL): they measure timing. Without root or
# nftables they print "SKIPPED: " and count as skipped.
function(amsys_add_deploy_test name script)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT;COST" "" ${ARGN})
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script})
  set(props LABELS deploy TIMEOUT ${ARG_TIMEOUT} SKIP_REGULAR_EXPRESSION "SKIPPED: "
      ENVIRONMENT "AMSYS_BIN=${CMAKE_BINARY_DIR}/bin")
  if(ARG_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  if(ARG_COST)
    list(APPEND props COST ${ARG_COST})
  endif()
  set_tests_properties(${name} PROPERTIES ${props})
endfunction()

amsys_add_deploy_test(Deploy.BenchUpDownIdempotentNothingLeft bench.sh TIMEOUT 60)
amsys_add_deploy_test(Deploy.BadInputRefusedBeforeAnythingStarts bad_input.sh TIMEOUT 120)
amsys_add_deploy_test(Deploy.TwoHostLockstepPaperEqualsSim two_host_lockstep.sh TIMEOUT 400 COST 90)
amsys_add_deploy_test(Deploy.TwoHostRealtime20s two_host_realtime.sh SERIAL TIMEOUT 150 COST 50)
amsys_add_deploy_test(Deploy.LinkCut300msFailsafeReportRecovery link_cut.sh SERIAL TIMEOUT 150 COST 40)
amsys_add_deploy_test(Deploy.Loss5PercentNoSafeDescent loss.sh SERIAL TIMEOUT 120 COST 30)
amsys_add_deploy_test(Deploy.UnicastDiscoveryWithoutMulticast unicast.sh TIMEOUT 150 COST 30)
amsys_add_deploy_test(Deploy.SshPlantAndControllerBehindRealSshd ssh.sh TIMEOUT 120 COST 20)
