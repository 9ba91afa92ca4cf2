// runtime::LoopLatency without DDS: the histogram's percentiles, the series from the stamps a
// command carries, the period counts, and who is named for the periods without a fresh command.
#include <gtest/gtest.h>

#include <random>

#include "amsys/runtime/loop_latency.hpp"

using namespace amsys;
using amsys::runtime::LatencyHistogram;
using amsys::runtime::LoopLatency;

namespace {

// A command answering measurement `k`, sent by the plant at t0: each hop 20 us, the estimator
// 5 us, the controller 10 us; `estimate_seq` and `seq` are the estimator's and controller's
// counters.
msg::ActuatorCommand command(std::uint64_t k, std::uint64_t estimate_seq, std::uint64_t seq,
                             std::int64_t t0) {
  msg::ActuatorCommand c{};
  c.measurement_seq = k;
  c.estimate_seq = estimate_seq;
  c.seq = seq;
  c.measurement_send_ns = t0;
  c.measurement_receive_ns = t0 + 20'000;
  c.estimate_send_ns = t0 + 25'000;
  c.estimate_receive_ns = t0 + 45'000;
  c.send_ns = t0 + 55'000;
  return c;
}
constexpr std::int64_t kLoopNs = 75'000;

}  // namespace

TEST(LatencyHistogram, BinsCoverEveryValueWithinOnePointSixPercent) {
  for (std::uint64_t v : {0ULL, 1ULL, 127ULL, 128ULL, 129ULL, 1000ULL, 65'535ULL, 1'000'000ULL,
                          123'456'789ULL, 1ULL << 40, (1ULL << 62) + 12345}) {
    const std::size_t b = LatencyHistogram::bin_of(v);
    ASSERT_LT(b, LatencyHistogram::kBins) << v;
    EXPECT_LE(LatencyHistogram::bin_lower(b), v) << v;
    EXPECT_GT(LatencyHistogram::bin_lower(b) + LatencyHistogram::bin_width(b), v) << v;
    EXPECT_LE(static_cast<double>(LatencyHistogram::bin_width(b)),
              std::max(1.0, 0.016 * static_cast<double>(v)))
        << v;
  }
}

TEST(LatencyHistogram, PercentilesOfUniformSamplesAreWhereTheyShouldBe) {
  LatencyHistogram h;
  // 1..100000 ns in random order: p50 = 50 us, p99 = 99 us within a bin.
  std::vector<std::int64_t> v(100000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::int64_t>(i + 1);
  std::shuffle(v.begin(), v.end(), std::mt19937(7));
  for (std::int64_t x : v) h.add(x);
  EXPECT_EQ(h.count(), 100000u);
  EXPECT_EQ(h.min_ns(), 1);
  EXPECT_EQ(h.max_ns(), 100000);
  EXPECT_NEAR(h.percentile_ns(0.5), 50000, 50000 * 0.016);
  EXPECT_NEAR(h.percentile_ns(0.99), 99000, 99000 * 0.016);
  EXPECT_NEAR(h.percentile_ns(0.999), 99900, 99900 * 0.016);
  EXPECT_LE(h.percentile_ns(1.0), 100000);
  const nlohmann::json j = h.summary_json();
  EXPECT_EQ(j["count"], 100000);
  EXPECT_NEAR(j["p50_us"].get<double>(), 50.0, 0.8);
  EXPECT_FALSE(j.contains("negative"));
}

TEST(LatencyHistogram, NegativeDurationsAreCountedApart) {
  LatencyHistogram h;
  h.add(-5);
  h.add(1000);
  EXPECT_EQ(h.count(), 1u);
  EXPECT_EQ(h.negative(), 1u);
  EXPECT_EQ(h.summary_json()["negative"], 1);
}

TEST(LoopLatency, EverySeriesComesFromTheStampsOfOneCommand) {
  LoopLatency l;
  for (std::uint64_t k = 0; k < 100; ++k) {
    const std::int64_t t0 = 1'000'000'000 + static_cast<std::int64_t>(k) * 1'000'000;
    l.on_command(command(k, k, k, t0), t0 + kLoopNs, false);
    l.end_period();
  }
  const auto p50_us = [&](LoopLatency::Series s) { return l.series(s).percentile_ns(0.5) / 1e3; };
  EXPECT_NEAR(p50_us(LoopLatency::loop), 75.0, 1.2);
  EXPECT_NEAR(p50_us(LoopLatency::plant_to_estimator), 20.0, 0.4);
  EXPECT_NEAR(p50_us(LoopLatency::estimator), 5.0, 0.1);
  EXPECT_NEAR(p50_us(LoopLatency::estimator_to_controller), 20.0, 0.4);
  EXPECT_NEAR(p50_us(LoopLatency::controller), 10.0, 0.2);
  EXPECT_NEAR(p50_us(LoopLatency::controller_to_plant), 20.0, 0.4);
  EXPECT_EQ(l.periods(), 100u);
  EXPECT_EQ(l.periods_without_fresh_command(), 0u);
  EXPECT_EQ(l.series(LoopLatency::loop).count(), 100u);
}

TEST(LoopLatency, CommandsWithoutStampsCountPeriodsButNoLatency) {
  LoopLatency l;
  msg::ActuatorCommand c{};  // amsys-sim's, or a peer's without the stamps
  for (std::uint64_t k = 0; k < 10; ++k) {
    c.measurement_seq = c.estimate_seq = c.seq = k;
    l.on_command(c, 0, false);
    l.end_period();
  }
  EXPECT_EQ(l.periods(), 10u);
  EXPECT_EQ(l.series(LoopLatency::loop).count(), 0u);
  EXPECT_TRUE(l.to_json()["loop"]["p50_us"].is_null());
}

TEST(LoopLatency, PeriodsWithoutAFreshCommandNameWhoSkippedThem) {
  LoopLatency l;
  l.end_period();  // before the first command: the loop is not closed yet, no period
  l.end_period();
  std::uint64_t est = 0, cmd = 0;
  const auto answer = [&](std::uint64_t k, bool late = false) {
    l.on_command(command(k, est++, cmd++, 1), 1 + kLoopNs, late);
  };
  answer(0);
  l.end_period();
  // Measurement 1: the estimator never answered it (no estimate, no gap in its counter).
  l.end_period();
  answer(2);
  l.end_period();
  // Measurement 3: estimated (estimate 2) but not answered by the controller.
  ++est;
  l.end_period();
  answer(4);
  l.end_period();
  // Measurement 5: answered (command 4) but the command never reached the plant.
  ++cmd;
  l.end_period();
  answer(6);
  l.end_period();
  // Measurement 7: its command came after the plant had stepped on (late).
  l.end_period();
  answer(7, true);
  answer(8);
  l.end_period();
  // The controller stopped: the periods after the last command are not counted.
  l.end_period();
  l.end_period();

  EXPECT_EQ(l.periods(), 9u);  // measurements 0..8
  EXPECT_EQ(l.periods_without_fresh_command(), 4u);
  EXPECT_EQ(l.late_commands(), 1u);
  EXPECT_EQ(l.skipped_by_estimator(), 1u);
  EXPECT_EQ(l.skipped_by_controller(), 1u);
  EXPECT_EQ(l.lost_to_plant(), 1u);
  // What a run's metrics.json says, and what the tests of a run check: the loop's count is the
  // periods with their fresh command plus the late ones.
  const nlohmann::json j = l.to_json();
  EXPECT_EQ(j["loop"]["count"].get<std::uint64_t>(),
            j["periods"].get<std::uint64_t>() -
                j["periods_without_fresh_command"].get<std::uint64_t>() +
                j["late_commands"].get<std::uint64_t>());
  EXPECT_EQ(j["without_fresh_command_by"]["estimator"], 1);
  EXPECT_EQ(j["without_fresh_command_by"]["controller"], 1);
  EXPECT_EQ(j["without_fresh_command_by"]["controller_to_plant"], 1);
  EXPECT_EQ(j["without_fresh_command_by"]["late"], 1);
  const std::string table = runtime::latency_table(j);
  EXPECT_NE(table.find("loop"), std::string::npos) << table;
  EXPECT_NE(table.find("without a fresh command 4 (44.444 %)"), std::string::npos) << table;
}

TEST(LoopLatency, ARestartedControllerStartsTheCountersOver) {
  LoopLatency l;
  l.on_command(command(100, 100, 100, 1), 1 + kLoopNs, false);
  l.end_period();
  // The controller restarted: its counter is back at 0; nothing is attributed for the jump.
  l.on_command(command(101, 101, 0, 1), 1 + kLoopNs, false);
  l.end_period();
  l.on_command(command(102, 102, 1, 1), 1 + kLoopNs, false);
  EXPECT_EQ(l.lost_to_plant(), 0u);
  EXPECT_EQ(l.skipped_by_estimator(), 0u);
}
