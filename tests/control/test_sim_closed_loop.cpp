// Closed-loop bounds of issue 4 item 11 on the paper scenario (docs/control.md §8), run in-process
// through the scenario runner that amsys-sim uses.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/sim/runner.hpp"

using namespace amsys;

namespace {

const std::string kRoot = AMSYS_SOURCE_DIR;

// Under AddressSanitizer a 70 s run takes about 100 times longer. The bounds are numbers of a
// deterministic computation, checked in the plain build; the sanitized build runs the code paths
// once on the short hover scenario (TunedHoldsTheOtherShippedScenariosWithinLimits).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#define SKIP_WHEN_SANITIZED() \
  if (kSanitized) GTEST_SKIP() << "70 s closed-loop bound: checked in the plain build"

sim::Metrics run(const std::string& profile, bool noise, bool faults, bool payload,
                 std::uint64_t seed = 1, const std::string& scenario = "paper.yaml") {
  const planning::Scenario sc = planning::load_scenario(kRoot + "/deploy/scenarios/" + scenario);
  const control::ControllerProfile p =
      control::load_controller_profile(kRoot + "/deploy/config/controller.yaml", profile);
  sim::RunOptions o;
  o.seed = seed;
  o.noise = noise;
  o.faults = faults;
  o.payload = payload;
  sim::ScenarioRunner runner(sc, model::default_vehicle_params(), p, o);
  const sim::Metrics m = runner.run();
  std::printf(
      "[ metrics  ] %s noise=%d faults=%d payload=%d seed=%llu: diverged=%d EE RMS %.2f mm "
      "max %.2f mm, violations %llu, guard clips %.4f %%, plant clips %llu, RTF %.0f\n",
      profile.c_str(), noise, faults, payload, static_cast<unsigned long long>(seed), m.diverged,
      m.overall.ee_rms_m * 1e3, m.overall.ee_max_m * 1e3,
      static_cast<unsigned long long>(m.limit_violation_steps), m.guard_clip_fraction * 100.0,
      static_cast<unsigned long long>(m.plant_clip_steps), m.real_time_factor);
  for (const sim::RecoveryMetrics& r : m.recoveries) {
    std::printf("[ recovery ] %-18s at %5.1f s: under 1 cm after %s s, under 1.5 cm after %s s\n",
                r.event.c_str(), r.time_s,
                r.under_1cm_s ? std::to_string(*r.under_1cm_s).c_str() : "never",
                r.under_1p5cm_s ? std::to_string(*r.under_1p5cm_s).c_str() : "never");
  }
  return m;
}

}  // namespace

// paper-stable without noise: stable through the payload and all faults, never outside the
// limits. Its slow fault recovery is expected (docs/control.md §5) and only reported above.
TEST(SimClosedLoop, PaperStableWithoutNoiseHoldsThroughFaultsAndPayloadWithinLimits) {
  SKIP_WHEN_SANITIZED();
  const sim::Metrics m = run("paper-stable", false, true, true);
  EXPECT_FALSE(m.diverged) << m.divergence_reason << " at " << m.diverged_at_s.value_or(-1);
  EXPECT_EQ(m.limit_violation_steps, 0u);
}

TEST(SimClosedLoop, PaperStableWithoutNoiseFaultsOrPayloadSettlesUnder5mmAfterEachMove) {
  SKIP_WHEN_SANITIZED();
  const sim::Metrics m = run("paper-stable", false, false, false);
  EXPECT_FALSE(m.diverged);
  ASSERT_EQ(m.goals.size(), 2u);
  for (const sim::GoalMetrics& g : m.goals) {
    EXPECT_LT(g.max_error_from_3s_after_m, 0.005) << "goal ending at " << g.end_s << " s";
  }
}

class TunedPaperScenario : public ::testing::TestWithParam<std::uint64_t> {};

// The tuned controller on the paper scenario as shipped: noise, faults and payload.
TEST_P(TunedPaperScenario, MeetsTheBoundsOfTheIssue) {
  SKIP_WHEN_SANITIZED();
  const sim::Metrics m = run("tuned", true, true, true, GetParam());
  ASSERT_FALSE(m.diverged) << m.divergence_reason << " at " << m.diverged_at_s.value_or(-1);
  EXPECT_EQ(m.limit_violation_steps, 0u);
  EXPECT_LT(m.guard_clip_fraction, 0.001);
  EXPECT_LT(m.overall.ee_rms_m, 0.01);
  EXPECT_LT(m.overall.ee_max_m, 0.04);
  EXPECT_EQ(m.recoveries.size(), 5u);
  for (const sim::RecoveryMetrics& r : m.recoveries) {
    ASSERT_TRUE(r.under_1cm_s.has_value()) << r.event << ": not back under 1 cm";
    EXPECT_LE(*r.under_1cm_s, 2.0) << r.event;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, TunedPaperScenario, ::testing::Values(1u, 2u, 3u));

TEST(SimClosedLoop, TunedWithoutNoiseAndFaultsIsUnder5mmRms) {
  SKIP_WHEN_SANITIZED();
  const sim::Metrics m = run("tuned", false, false, true);
  EXPECT_FALSE(m.diverged);
  EXPECT_LT(m.overall.ee_rms_m, 0.005);
}

// The other shipped scenarios (hover; ramped, cleared and temporary faults with the payload): the
// default controller holds them within the limits.
TEST(SimClosedLoop, TunedHoldsTheOtherShippedScenariosWithinLimits) {
  for (const char* scenario : {"hover.yaml", "ramped-fault.yaml"}) {
    if (kSanitized && std::string(scenario) != "hover.yaml") continue;
    const sim::Metrics m = run("tuned", true, true, true, 1, scenario);
    EXPECT_FALSE(m.diverged) << scenario << ": " << m.divergence_reason;
    EXPECT_EQ(m.limit_violation_steps, 0u) << scenario;
    EXPECT_EQ(m.plant_clip_steps, 0u) << scenario;
  }
}
