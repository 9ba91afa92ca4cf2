// A realtime run of deploy/launch.sh whose metrics.json carries the loop latency (domain 135).
// Sanity of the figures only: how fast the loop is, is for the benchmarks (docs/benchmarks.md,
// "Loop latency").
#include <gtest/gtest.h>

#include "../transport/process.hpp"
#include "latency_checks.hpp"

namespace fs = std::filesystem;
using namespace amsys;
using namespace amsys::test;

namespace {

constexpr int kDomainLaunch = 135;

// A realtime run as a user starts it: the launcher, the recorder, the report.
TEST(LatencyInARun, RealtimeRunHasTheLoopLatencyInMetricsAndSummary) {
  const fs::path dir = fresh_dir("latency_realtime_run");
  const std::string cmd = std::string(AMSYS_SOURCE_DIR) + "/deploy/launch.sh --deployment " +
                          AMSYS_SOURCE_DIR + "/deploy/deployments/mixed-vendor.yaml --scenario " +
                          AMSYS_SOURCE_DIR + "/tests/latency/latency_hover.yaml --bin " +
                          AMSYS_BIN_DIR + " --domain " + std::to_string(kDomainLaunch) + " --out " +
                          (dir / "run").string() + " --log-level warn";
  const test::CommandResult r = test::run(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json m = read_json(dir / "run" / "metrics.json");
  ASSERT_TRUE(m.is_object()) << "no metrics.json";
  ASSERT_TRUE(m.contains("latency")) << "metrics.json has no latency entry";
  // 4 s at 1 kHz; the loop closes within the first second or so.
  expect_sane(m["latency"], 2000);
  EXPECT_TRUE(m["latency"].contains("holds"));
  std::ifstream s(dir / "run" / "summary.md");
  const std::string summary((std::istreambuf_iterator<char>(s)), {});
  EXPECT_NE(summary.find("## Loop latency"), std::string::npos);
  EXPECT_NE(summary.find("fig_latency.png"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "run" / "fig_latency.png"));
}

}  // namespace
