// `amsys-latency loop` for 2 s on each vendor pairing of the loop's three hops, over both vendors
// on loopback (domains 131-134). Sanity of the figures only: how fast the loop is, is for the
// benchmarks (docs/benchmarks.md, "Loop latency").
#include <gtest/gtest.h>

#include "../transport/process.hpp"
#include "latency_checks.hpp"

namespace fs = std::filesystem;
using namespace amsys;
using namespace amsys::test;

namespace {

constexpr int kDomainLoop = 131;  // 131-134, one per pairing

struct Pairing {
  const char* name;
  const char* plant;
  const char* estimator;
  const char* controller;
};

// Four runs put each hop on all four writer -> reader pairings.
const Pairing kPairings[] = {
    {"all_fastdds", "fastdds", "fastdds", "fastdds"},
    {"all_cyclonedds", "cyclonedds", "cyclonedds", "cyclonedds"},
    {"fastdds_cyclonedds_fastdds", "fastdds", "cyclonedds", "fastdds"},
    {"cyclonedds_fastdds_cyclonedds", "cyclonedds", "fastdds", "cyclonedds"},
};

class LatencyLoop : public ::testing::TestWithParam<int> {};

TEST_P(LatencyLoop, TwoSecondsOfTheLoopGiveEveryHop) {
  const Pairing& p = kPairings[GetParam()];
  const fs::path dir = fresh_dir(std::string("latency_loop_") + p.name);
  const std::string cmd = test::bin("amsys-latency") + " --domain " +
                          std::to_string(kDomainLoop + GetParam()) +
                          " loop --duration 2 --plant-dds " + p.plant + " --estimator-dds " +
                          p.estimator + " --controller-dds " + p.controller +
                          " --planner-dds fastdds --supervisor-dds cyclonedds --log-dir " +
                          (dir / "logs").string() + " --json " + (dir / "loop.json").string();
  const test::CommandResult r = test::run(cmd);
  std::printf("%s\n", r.out.c_str());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("controller_to_plant"), std::string::npos) << "no table printed";
  const nlohmann::json j = read_json(dir / "loop.json");
  ASSERT_TRUE(j.is_object()) << "no --json file";
  EXPECT_EQ(j["services"]["plant"]["dds"], p.plant);
  EXPECT_EQ(j["services"]["controller"]["dds"], p.controller);
  // 2 s at 1 kHz, less the start (discovery across vendors, the first plan: up to about a
  // second here): at least half a second's periods.
  expect_sane(j["latency"], 500);
}

INSTANTIATE_TEST_SUITE_P(Pairings, LatencyLoop, ::testing::Range(0, 4),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(kPairings[i.param].name);
                         });

TEST(LatencyLoop, BadUsageIsOneLineAndExitTwo) {
  const test::CommandResult r =
      test::run(test::bin("amsys-latency") + " loop --duration 1 --plant-dds opendds");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown DDS vendor 'opendds'"), std::string::npos) << r.out;
  const test::CommandResult d =
      test::run(test::bin("amsys-latency") + " loop --deployment /nonexistent.yaml");
  EXPECT_EQ(d.exit_code, 2) << d.out;
  EXPECT_NE(d.out.find("no such file"), std::string::npos) << d.out;
}

}  // namespace
