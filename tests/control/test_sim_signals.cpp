#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "amsys/planning/scenario.hpp"
#include "amsys/sim/metrics.hpp"
#include "amsys/sim/signals.hpp"
#include "amsys/util/config.hpp"
#include "amsys/util/csv.hpp"

using namespace amsys;
using amsys::sim::StepRecord;

namespace {

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("amsys_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, ',');) out.push_back(x);
  return out;
}

planning::Scenario small_scenario() {
  return planning::parse_scenario(util::ConfigNode::load_string(R"(
name: metrics
duration_s: 10
initial_zeta: [0, 0, 1, 0, 0, 0]
goals:
  - {start_s: 8, duration_s: 1, position: [0, 0, 0.72], rotation: [[0, -1, 0], [0, 0, 1], [-1, 0, 0]]}
events:
  - {at_s: 4, type: fault, actuator: rotor1, loss: 0.2}
)",
                                                                "m.yaml"));
}

}  // namespace

TEST(SimCsv, ValuesReadBackBitForBit) {
  const std::string dir = temp_dir("csv");
  const std::string path = dir + "/a.csv";
  const double values[] = {0.1, 1.0 / 3.0, -1e-300, 6.02214076e23, 0.0, -0.0, 123456789.125};
  {
    util::CsvWriter w(path, {"seq", "t[s]", "v[m]"});
    for (std::int64_t i = 0; i < 7; ++i) {
      w.add(i).add(i * 1e-3).add(values[i]);
      w.end_row();
    }
    EXPECT_EQ(w.rows(), 7u);
  }
  const auto lines = lines_of(path);
  ASSERT_EQ(lines.size(), 8u);
  EXPECT_EQ(lines[0], "seq,t[s],v[m]");
  for (int i = 0; i < 7; ++i) {
    const auto f = split(lines[i + 1]);
    ASSERT_EQ(f.size(), 3u);
    EXPECT_EQ(f[0], std::to_string(i));
    const double back = std::strtod(f[2].c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&back, &values[i], sizeof back), 0) << f[2];
  }
  std::filesystem::remove_all(dir);
}

TEST(SimCsv, RowsWithTheWrongNumberOfValuesAreRefused) {
  const std::string dir = temp_dir("csv2");
  util::CsvWriter w(dir + "/b.csv", {"a", "b"});
  w.add(1.0);
  EXPECT_THROW(w.end_row(), std::logic_error);
  w.add(1.0).add(2.0);
  EXPECT_THROW(w.add(3.0), std::logic_error);
  EXPECT_THROW(util::CsvWriter(dir + "/no/such/dir/c.csv", {"a"}), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(SimSignals, EveryGroupHasAUnitOnEveryColumnAndMatchingRows) {
  const std::string dir = temp_dir("signals");
  {
    sim::SignalRecorder rec(dir, 2);
    StepRecord r;
    for (std::uint64_t k = 0; k < 5; ++k) {
      r.seq = k;
      r.t_s = k * 1e-3;
      rec.record(r);
    }
    rec.close();
  }
  for (sim::SignalGroup g : sim::kAllSignalGroups) {
    const auto cols = sim::group_columns(g);
    const auto lines = lines_of(dir + "/" + sim::group_file_name(g));
    ASSERT_EQ(lines.size(), 4u) << sim::group_file_name(g);  // header + steps 0, 2, 4
    EXPECT_EQ(split(lines[0]), cols);
    for (std::size_t i = 1; i < cols.size(); ++i) {
      EXPECT_NE(cols[i].find('['), std::string::npos) << cols[i];
      EXPECT_EQ(cols[i].back(), ']') << cols[i];
    }
    EXPECT_EQ(split(lines[3]).size(), cols.size());
    EXPECT_EQ(split(lines[3])[0], "4");
  }
  std::filesystem::remove_all(dir);
}

namespace {
sim::Vec6 limits(double rotor, double j1, double j2, double sign) {
  const double f = sign > 0 ? rotor : 0.0;
  sim::Vec6 v;
  v << f, f, f, f, sign * j1, sign * j2;
  return v;
}
}  // namespace

TEST(SimMetrics, RecoveryIsWhenTheMovingRmsStaysUnderTheThreshold) {
  const planning::Scenario sc = small_scenario();
  sim::MetricsAccumulator acc(sc, limits(6, 0.7, 0.4, -1), limits(6, 0.7, 0.4, +1));
  StepRecord r;
  r.u << 3, 3, 3, 3, 0, 0;
  for (std::uint64_t k = 0; k < 10000; ++k) {
    r.seq = k;
    r.t_s = k * 1e-3;
    // 1 mm everywhere except 5 cm during [4, 5) s.
    r.ee_position_error_m = (k >= 4000 && k < 5000) ? 0.05 : 0.001;
    r.u[0] = k == 100 ? 6.5 : 3.0;                     // one step above the 6 N limit
    r.guard_clipped = k % 5000 == 7;                   // two steps
    r.reference.position[0] = k < 8000 ? 0.0 : 0.002;  // ζ_x error 2 mm from 8 s
    ASSERT_TRUE(acc.add(r));
  }
  const sim::Metrics m = acc.finish(0.1);
  EXPECT_FALSE(m.diverged);
  EXPECT_EQ(m.steps, 10000u);
  ASSERT_EQ(m.recoveries.size(), 1u);
  const sim::RecoveryMetrics& rec = m.recoveries[0];
  EXPECT_EQ(rec.time_s, 4.0);
  EXPECT_EQ(rec.window_end_s, 8.0);  // the goal start ends the window
  // With a 500-sample window, the RMS is under 1 cm once at most 19 samples of 5 cm remain in it
  // (step 5480), under 1.5 cm once at most 44 remain (step 5455).
  ASSERT_TRUE(rec.under_1cm_s.has_value());
  ASSERT_TRUE(rec.under_1p5cm_s.has_value());
  EXPECT_NEAR(*rec.under_1cm_s, 1.480, 1e-9);
  EXPECT_NEAR(*rec.under_1p5cm_s, 1.455, 1e-9);
  EXPECT_NEAR(rec.peak_moving_rms_m, 0.05, 1e-12);
  // Phases: hover, the fault, the move, the goal reached.
  ASSERT_EQ(m.phases.size(), 4u);
  EXPECT_EQ(m.phases[1].name, "rotor1 -20%");
  EXPECT_EQ(m.phases[1].error.samples, 4000u);
  EXPECT_NEAR(m.phases[1].error.ee_max_m, 0.05, 1e-15);
  EXPECT_NEAR(m.phases[0].error.ee_rms_m, 0.001, 1e-15);
  EXPECT_NEAR(m.overall.ee_rms_m, std::sqrt((1000 * 0.0025 + 9000 * 1e-6) / 10000), 1e-12);
  EXPECT_EQ(m.limit_violation_steps, 1u);
  EXPECT_EQ(m.limit_violations[0], 1u);
  EXPECT_EQ(m.u_seen_max[0], 6.5);
  EXPECT_EQ(m.guard_clip_steps, 2u);
  EXPECT_NEAR(m.zeta_rms[0], std::sqrt(2000 * 4e-6 / 10000), 1e-15);
  EXPECT_NEAR(m.real_time_factor, 100.0, 1e-9);
  ASSERT_EQ(m.goals.size(), 1u);
  EXPECT_NEAR(m.goals[0].max_error_from_3s_after_m, 0.0, 0.0);  // 9 s + 3 s is past the end
  const nlohmann::json j = sim::to_json(m);
  EXPECT_EQ(j["recovery"][0]["event"], "rotor1 -20%");
  EXPECT_EQ(j["limit_violation_steps"], 1);
}

TEST(SimMetrics, NotBackUnderTheThresholdBeforeTheNextEventIsNotRecovered) {
  const planning::Scenario sc = small_scenario();
  sim::MetricsAccumulator acc(sc, limits(6, 0.7, 0.4, -1), limits(6, 0.7, 0.4, +1));
  StepRecord r;
  for (std::uint64_t k = 0; k < 10000; ++k) {
    r.seq = k;
    r.t_s = k * 1e-3;
    r.ee_position_error_m = (k >= 4000 && k < 7990) ? 0.012 : 0.001;
    acc.add(r);
  }
  const sim::Metrics m = acc.finish(1.0);
  ASSERT_EQ(m.recoveries.size(), 1u);
  EXPECT_FALSE(m.recoveries[0].under_1cm_s.has_value());  // still above when the move starts
  ASSERT_TRUE(m.recoveries[0].under_1p5cm_s.has_value());
  EXPECT_EQ(*m.recoveries[0].under_1p5cm_s, 0.0);  // never above 1.5 cm
  EXPECT_TRUE(sim::to_json(m)["recovery"][0]["under_1cm_s"].is_null());
}

TEST(SimMetrics, TiltBeyondTheLimitIsDivergence) {
  const planning::Scenario sc = small_scenario();
  sim::MetricsAccumulator acc(sc, limits(6, 0.7, 0.4, -1), limits(6, 0.7, 0.4, +1));
  StepRecord r;
  bool going = true;
  std::uint64_t k = 0;
  for (; k < 10000 && going; ++k) {
    r.seq = k;
    r.t_s = k * 1e-3;
    r.q[4] = k * 1e-3 * 0.5;  // θ grows 0.5 rad/s: 1.2 rad passed at 2.4 s
    going = acc.add(r);
  }
  const sim::Metrics m = acc.finish(1.0);
  EXPECT_TRUE(m.diverged);
  ASSERT_TRUE(m.diverged_at_s.has_value());
  EXPECT_NEAR(*m.diverged_at_s, 2.401, 1e-9);
  EXPECT_EQ(k, 2402u);
  EXPECT_FALSE(acc.add(r));
  StepRecord bad;
  bad.q[0] = std::nan("");
  sim::MetricsAccumulator acc2(sc, limits(6, 0.7, 0.4, -1), limits(6, 0.7, 0.4, +1));
  EXPECT_FALSE(acc2.add(bad));
  EXPECT_EQ(acc2.finish(1.0).divergence_reason, "non-finite state or command");
}
