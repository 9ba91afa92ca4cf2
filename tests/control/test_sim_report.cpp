// amsys-report on a run folder of the amsys-sim layout: every figure and the summary appear, and
// a folder that is not a run is refused.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "amsys/planning/scenario.hpp"
#include "amsys/sim/metrics.hpp"
#include "amsys/sim/signals.hpp"
#include "amsys/util/config.hpp"

namespace fs = std::filesystem;
using namespace amsys;

namespace {

int run(const std::string& cmd, std::string& output) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) output += buf.data();
  const int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// A 12 s synthetic run: a move, then a rotor fault the loop "recovers" from.
fs::path synthetic_run() {
  const fs::path d = fs::temp_directory_path() / ("amsys_report_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const planning::Scenario sc =
      planning::parse_scenario(util::ConfigNode::load_string(R"(
name: synthetic
duration_s: 12
initial_zeta: [0, 0, 1, 0, 0, 0]
goals:
  - {start_s: 1, duration_s: 3, position: [0, 0, 0.72], rotation: [[0, -1, 0], [0, 0, 1], [-1, 0, 0]]}
events:
  - {at_s: 6, type: fault, actuator: rotor3, loss: 0.3}
)",
                                                             "synthetic.yaml"));
  sim::Vec6 lo, hi;
  lo << 0, 0, 0, 0, -0.7, -0.4;
  hi << 6, 6, 6, 6, 0.7, 0.4;
  sim::MetricsAccumulator acc(sc, lo, hi);
  sim::SignalRecorder rec(d.string(), 5);
  for (std::uint64_t k = 0; k < 12000; ++k) {
    sim::StepRecord r;
    r.seq = k;
    r.t_s = k * 1e-3;
    const double after = r.t_s - 6.0;
    r.q << 0.01 * std::sin(r.t_s), 0, 1, 0, 0.01 * std::cos(r.t_s), 0, 0, 0;
    r.ee_position = sim::Vec3(0, 0, 0.72);
    r.ee_ref_position = r.ee_position;
    r.ee_position_error_m = after > 0 ? 0.03 * std::exp(-3 * after) + 0.002 : 0.002;
    r.u << 2.9, 2.9, after > 0 ? 4.1 : 2.9, 2.9, 0.01, -0.01;
    r.u_unclipped = r.u;
    if (after > 0) r.actuator_efficiency[2] = 0.7;
    rec.record(r);
    acc.add(r);
  }
  rec.close();
  sim::write_metrics_json(d.string(), acc.finish(0.05),
                          {{"profile", "none"}, {"seed", 1}, {"noise", false}, {"faults", true}});
  return d;
}

}  // namespace

TEST(SimReport, WritesEveryFigureAndASummaryWithTheMetrics) {
  const fs::path d = synthetic_run();
  std::string out;
  ASSERT_EQ(run(std::string(AMSYS_REPORT) + " " + d.string(), out), 0) << out;
  for (const char* f : {"fig_faults.png", "fig_quadrotor.png", "fig_joints.png",
                        "fig_task_space.png", "fig_inputs.png"}) {
    ASSERT_TRUE(fs::exists(d / f)) << f;
    EXPECT_GT(fs::file_size(d / f), 10000u) << f;
  }
  std::ifstream s(d / "summary.md");
  std::stringstream ss;
  ss << s.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("rotor3 -30%"), std::string::npos);
  EXPECT_NE(text.find("| diverged | no |"), std::string::npos);
  EXPECT_NE(text.find("Recovery after events"), std::string::npos);
  // A recorder's folder has no metrics.json: figures and a summary that says so.
  fs::remove(d / "metrics.json");
  out.clear();
  ASSERT_EQ(run(std::string(AMSYS_REPORT) + " --no-figures " + d.string(), out), 0) << out;
  std::ifstream s2(d / "summary.md");
  std::stringstream ss2;
  ss2 << s2.rdbuf();
  EXPECT_NE(ss2.str().find("No metrics.json"), std::string::npos);
  fs::remove_all(d);
}

TEST(SimReport, AFolderThatIsNotARunIsAUsageError) {
  std::string out;
  EXPECT_EQ(run(std::string(AMSYS_REPORT) + " /nonexistent/folder", out), 2) << out;
  EXPECT_NE(out.find("amsys-report: error:"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run(std::string(AMSYS_REPORT) + " " + fs::temp_directory_path().string(), out), 2)
      << out;
}
