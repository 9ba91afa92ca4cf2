// The secure loop: the five services and the recorder in lockstep with DDS Security on, on
// all-fastdds, all-cyclonedds and mixed-vendor (plant and estimator on Cyclone DDS, the rest on
// Fast DDS, as tests/services/test_distributed.cpp); every metric the recorder computes equals
// amsys-sim's for the same scenario (docs/security.md). Domains 112-114.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "../services/lockstep_compare.hpp"

using namespace amsys;

namespace {

class SecureLockstep : public ::testing::TestWithParam<int> {};

TEST_P(SecureLockstep, RecordedMetricsEqualAmsysSimWithSecurityOn) {
  const test::LoopDeployment& dep = test::kLoopDeployments[GetParam()];
  const int domain = 112 + GetParam();
  const std::string scenario = test::scenario_path("tests/security/short_events.yaml");
  const std::string dir = ::testing::TempDir() + "amsys-secure-lockstep-" + dep.name;
  test::run("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string ks = dir + "/keystore";
  const auto made =
      test::run(test::bin("amsys-security") + " --policy " +
                test::scenario_path("deploy/security/policy.yaml") + " --keystore " + ks);
  ASSERT_EQ(made.exit_code, 0) << made.out;
  const auto sim = test::run(test::bin("amsys-sim") + " --quiet --scenario " + scenario +
                             " --out " + dir + "/sim");
  ASSERT_EQ(sim.exit_code, 0) << sim.out;

  test::Child recorder({test::bin("amsys-record"), "--dds", dep.recorder, "--domain",
                        std::to_string(domain), "--mode", "lockstep", "--out", dir + "/rec",
                        "--scenario", scenario, "--profile", "tuned", "--security", ks},
                       dir + "/record.log");
  ASSERT_TRUE(test::wait_for_line(dir + "/record.log", "amsys-record: recording", 20))
      << "the recorder did not start";
  test::Vendors vendors = dep.vendors;
  vendors.plant_args = {"--truth-readers", "1"};
  vendors.all_args = {"--security", ks};
  test::System system(domain, "lockstep", scenario, vendors, dir);
  const int supervisor_exit = system.child("supervisor").wait();  // ends with the scenario
  system.stop_all();
  EXPECT_EQ(supervisor_exit, 0) << system.log_tails();
  recorder.signal(SIGTERM);
  EXPECT_EQ(recorder.wait(), 0);
  for (const char* service : {"plant", "estimator", "planner", "controller", "supervisor"}) {
    EXPECT_TRUE(system.log_has(service, "DDS Security on")) << service << " ran without security";
  }

  const nlohmann::json sim_metrics = test::read_json(dir + "/sim/metrics.json");
  const nlohmann::json rec_metrics = test::read_json(dir + "/rec/metrics.json");
  ASSERT_TRUE(sim_metrics.is_object()) << "amsys-sim wrote no metrics.json";
  ASSERT_TRUE(rec_metrics.is_object()) << "the recorder wrote no metrics.json\n"
                                       << system.log_tails();
  std::vector<std::string> diffs;
  test::compare_metrics(sim_metrics, rec_metrics, "", diffs);
  std::printf("%s: %zu metric values differ from amsys-sim's; EE RMS %s m (sim %s m)\n", dep.name,
              diffs.size(), rec_metrics["overall"]["ee_position_rms_m"].dump().c_str(),
              sim_metrics["overall"]["ee_position_rms_m"].dump().c_str());
  const nlohmann::json rec_run = rec_metrics["run"]["recorder"];
  EXPECT_EQ(rec_run["steps"], 6000) << rec_run.dump();
  EXPECT_EQ(rec_run["steps_before_first_answer"], 0) << rec_run.dump();
  EXPECT_EQ(rec_run["steps_without_truth"], 0) << rec_run.dump();
  EXPECT_EQ(rec_run["late_samples"], 0) << rec_run.dump();
  std::string first;
  for (std::size_t i = 0; i < diffs.size() && i < 10; ++i) first += "  " + diffs[i] + "\n";
  EXPECT_TRUE(diffs.empty()) << "the secure run's metrics differ from amsys-sim's:\n" << first;
}

INSTANTIATE_TEST_SUITE_P(Deployments, SecureLockstep, ::testing::Range(0, 3), [](const auto& info) {
  return std::string(test::kLoopDeployments[info.param].name);
});

}  // namespace
