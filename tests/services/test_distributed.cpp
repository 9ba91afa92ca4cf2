// The five services over real DDS on loopback (domains 200-215).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "amsys/transport/transport.hpp"
#include "amsys/util/system.hpp"
#include "lockstep_compare.hpp"
#include "system.hpp"

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;

namespace {

std::unique_ptr<Participant> observer(int domain, LoopMode mode, Vendor v = Vendor::cyclonedds) {
  ParticipantConfig c;
  c.vendor = v;
  c.domain = domain;
  c.mode = mode;
  return Participant::create(c);
}

// truth.csv of amsys-sim: seq -> q (8 values).
std::map<std::uint64_t, std::array<double, 8>> read_sim_truth(const std::string& file) {
  std::map<std::uint64_t, std::array<double, 8>> rows;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header: seq,t[s],x[m],...
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');
    const auto seq = std::stoull(cell);
    std::getline(ss, cell, ',');  // t
    std::array<double, 8> q{};
    for (double& v : q) {
      std::getline(ss, cell, ',');
      v = std::strtod(cell.c_str(), nullptr);
    }
    rows[seq] = q;
  }
  return rows;
}

std::string log_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + name;
  test::run("rm -rf " + dir + " && mkdir -p " + dir);
  return dir;
}

class LockstepPaperScenario : public ::testing::TestWithParam<int> {};

// The 70 s paper scenario in lockstep over DDS with all five services and the recorder: every
// truth sample equals amsys-sim's to the bit, and so does every figure of the metrics the
// recorder computes from what it recorded.
TEST_P(LockstepPaperScenario, TruthAndRecordedMetricsAreBitIdenticalToAmsysSim) {
  const test::LoopDeployment& dep = test::kLoopDeployments[GetParam()];
  const int domain = 200 + GetParam();
  const std::string scenario = test::scenario_path("deploy/scenarios/paper.yaml");
  const std::string dir = log_dir(std::string("lockstep_") + dep.name);
  const auto sim = test::run(test::bin("amsys-sim") + " --quiet --scenario " + scenario +
                             " --out " + dir + "/sim");
  ASSERT_EQ(sim.exit_code, 0) << sim.out;
  const auto expected = read_sim_truth(dir + "/sim/truth.csv");
  ASSERT_GT(expected.size(), 6000u);

  // Every truth sample of the distributed run, by seq.
  std::vector<std::array<double, 8>> got(80000);
  std::vector<std::atomic<char>> have(80000);  // written by the reader's thread
  std::atomic<std::uint64_t> received{0};
  auto obs = observer(domain, LoopMode::lockstep);
  auto truth = obs->reader<msg::Truth>(TopicId::truth, {.on_data = [&](const msg::Truth& t) {
                                         if (t.seq >= got.size()) return;
                                         got[t.seq] = t.q;
                                         have[t.seq] = 1;
                                         received.fetch_add(1);
                                       }});
  // The recorder first, as the launcher starts it; the plant's start barrier waits for both
  // readers of truth (this observer and the recorder).
  test::Child recorder(
      {test::bin("amsys-record"), "--dds", dep.recorder, "--domain", std::to_string(domain),
       "--mode", "lockstep", "--out", dir + "/rec", "--scenario", scenario, "--profile", "tuned"},
      dir + "/record.log");
  ASSERT_TRUE(test::wait_for_line(dir + "/record.log", "amsys-record: recording", 20))
      << "the recorder did not start";
  test::Vendors vendors = dep.vendors;
  vendors.plant_args = {"--truth-readers", "2"};
  test::System system(domain, "lockstep", scenario, vendors, dir);
  const int supervisor_exit = system.child("supervisor").wait();  // ends with the scenario
  const std::int64_t t_end = util::monotonic_ns();
  // The observer may still be taking the last samples: wait (3 s at most) until every row of
  // amsys-sim's truth is in.
  const auto all_in = [&] {
    for (const auto& row : expected)
      if (!have[row.first]) return false;
    return true;
  };
  while (util::monotonic_ns() - t_end < 3'000'000'000LL && !all_in()) {
    std::this_thread::sleep_for(50ms);
  }
  system.stop_all();
  EXPECT_EQ(supervisor_exit, 0) << system.log_tails();
  recorder.signal(SIGTERM);
  EXPECT_EQ(recorder.wait(), 0);

  std::size_t missing = 0, differing = 0;
  double max_diff = 0;
  std::uint64_t first_differing = 0;
  for (const auto& [seq, q] : expected) {
    if (!have[seq]) {
      ++missing;
      continue;
    }
    for (int i = 0; i < 8; ++i) {
      const double d = std::abs(got[seq][i] - q[i]);
      max_diff = std::max(max_diff, d);
      if (got[seq][i] != q[i] && differing++ == 0) first_differing = seq;
    }
  }
  std::printf(
      "%s: %llu truth samples received; %zu sim rows compared, %zu missing, %zu values "
      "differ (max |diff| %.3g, first at seq %llu)\n",
      dep.name, static_cast<unsigned long long>(received.load()), expected.size(), missing,
      differing, max_diff, static_cast<unsigned long long>(first_differing));
  EXPECT_EQ(missing, 0u) << system.log_tails();
  EXPECT_EQ(differing, 0u) << "the distributed lockstep run is not bit-identical to amsys-sim";

  const nlohmann::json sim_metrics = test::read_json(dir + "/sim/metrics.json");
  const nlohmann::json rec_metrics = test::read_json(dir + "/rec/metrics.json");
  ASSERT_TRUE(sim_metrics.is_object()) << "amsys-sim wrote no metrics.json";
  ASSERT_TRUE(rec_metrics.is_object()) << "the recorder wrote no metrics.json";
  std::vector<std::string> diffs;
  test::compare_metrics(sim_metrics, rec_metrics, "", diffs);
  std::printf("%s: recorder metrics: %zu values differ from amsys-sim's; EE RMS %s m (sim %s m)\n",
              dep.name, diffs.size(), rec_metrics["overall"]["ee_position_rms_m"].dump().c_str(),
              sim_metrics["overall"]["ee_position_rms_m"].dump().c_str());
  // Every step assembled from its own samples: none skipped, none carried from the step before.
  const nlohmann::json rec_run = rec_metrics["run"]["recorder"];
  EXPECT_EQ(rec_run["steps"], 70000) << rec_run.dump();
  EXPECT_EQ(rec_run["steps_before_first_answer"], 0) << rec_run.dump();
  EXPECT_EQ(rec_run["steps_without_truth"], 0) << rec_run.dump();
  EXPECT_EQ(rec_run["late_samples"], 0) << rec_run.dump();
  for (const auto& [part, n] : rec_run["steps_with_the_part_before"].items()) {
    EXPECT_EQ(n, 0) << part;
  }
  std::string first;
  for (std::size_t i = 0; i < diffs.size() && i < 10; ++i) first += "  " + diffs[i] + "\n";
  EXPECT_TRUE(diffs.empty()) << "the recorded run's metrics differ from amsys-sim's:\n" << first;
}

INSTANTIATE_TEST_SUITE_P(Deployments, LockstepPaperScenario, ::testing::Range(0, 3),
                         [](const auto& info) {
                           return std::string(test::kLoopDeployments[info.param].name);
                         });

}  // namespace
