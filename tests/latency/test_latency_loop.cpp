// `amsys-latency loop` for 2 s on each vendor pairing of the loop's three hops, over both vendors
// on loopback (domains 131-134); the vendors' threads under --cpu and --rt-priority (136-137).
// Sanity of the figures only: how fast the loop is, is for the benchmarks (docs/benchmarks.md,
// "Loop latency").
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>

#include <chrono>
#include <thread>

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
  // --security goes to every service, each with its own identity: a missing keystore is refused
  // before any service starts, and one identity for all is refused.
  const test::CommandResult k =
      test::run(test::bin("amsys-latency") + " --security /nonexistent-keystore loop");
  EXPECT_EQ(k.exit_code, 2) << k.out;
  EXPECT_NE(k.out.find("no such keystore folder: /nonexistent-keystore"), std::string::npos)
      << k.out;
  const test::CommandResult i =
      test::run(test::bin("amsys-latency") + " --security /tmp --security-identity plant loop");
  EXPECT_EQ(i.exit_code, 2) << i.out;
  EXPECT_NE(i.out.find("--security-identity: not with loop"), std::string::npos) << i.out;
}

}  // namespace

namespace {

// The vendors' own threads (Cyclone's recv, tev, dq.*, gc; Fast DDS's receive and event threads)
// are started after --cpu and --rt-priority are applied, so they must have inherited both: a
// receive thread left at normal priority on another core would put the loop back at the mercy of
// every other process (domains 136-137).
class VendorThreads : public ::testing::TestWithParam<const char*> {};

TEST_P(VendorThreads, FollowTheServicesPriorityAndCore) {
  const int domain = std::string(GetParam()) == "fastdds" ? 136 : 137;
  const fs::path dir = fresh_dir(std::string("vendor_threads_") + GetParam());
  test::Child plant(
      {test::bin("amsys-plant"), "--dds", GetParam(), "--domain", std::to_string(domain),
       "--rt-priority", "80", "--cpu", "1", "--duration", "3", "--log-level", "info"},
      (dir / "plant.log").string());
  ASSERT_TRUE(test::wait_for_line((dir / "plant.log").string(), "realtime mode", 10))
      << "the plant did not start";
  if (test::file_has_line((dir / "plant.log").string(), "SCHED_FIFO not permitted")) {
    plant.signal(SIGTERM);
    GTEST_SKIP() << "SCHED_FIFO is not permitted here";
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the vendor's threads are up
  std::size_t threads = 0;
  for (const auto& t : fs::directory_iterator("/proc/" + std::to_string(plant.pid()) + "/task")) {
    const pid_t tid = std::stoi(t.path().filename().string());
    std::ifstream comm(t.path() / "comm");
    std::string name;
    std::getline(comm, name);
    SCOPED_TRACE(name);
    EXPECT_EQ(sched_getscheduler(tid), SCHED_FIFO);
    sched_param p{};
    ASSERT_EQ(sched_getparam(tid, &p), 0);
    EXPECT_EQ(p.sched_priority, 80);
    cpu_set_t set;
    ASSERT_EQ(sched_getaffinity(tid, sizeof set, &set), 0);
    EXPECT_EQ(CPU_COUNT(&set), 1);
    EXPECT_TRUE(CPU_ISSET(1, &set));
    ++threads;
  }
  std::printf("%s: %zu threads, all SCHED_FIFO 80 on core 1\n", GetParam(), threads);
  EXPECT_GE(threads, 4u) << "the vendor's threads were not there";
  EXPECT_EQ(plant.wait(), 0);
}

INSTANTIATE_TEST_SUITE_P(Vendors, VendorThreads, ::testing::Values("fastdds", "cyclonedds"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           return std::string(i.param);
                         });

}  // namespace
