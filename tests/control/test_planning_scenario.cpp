#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "amsys/planning/scenario.hpp"
#include "amsys/util/config.hpp"
#include "amsys/util/errors.hpp"

using namespace amsys::planning;
using amsys::ConfigError;
using amsys::util::ConfigNode;

namespace {

const std::string kScenarios = std::string(AMSYS_SOURCE_DIR) + "/deploy/scenarios/";

// A valid scenario; each test breaks one thing in it.
const std::string kGood = R"(
name: t
duration_s: 20
initial_zeta: [0, 0, 1, 0, 0, 0]
noise: {mean: 1.0e-3, std: 5.0e-3}
goals:
  - start_s: 2
    duration_s: 3
    position: [0, 0, 0.72]
    rotation: [[0, -1, 0], [0, 0, 1], [-1, 0, 0]]
events:
  - {at_s: 8, type: fault, actuator: rotor2, loss: 0.3, ramp_s: 1}
  - {at_s: 4, type: payload_attach, mass_kg: 0.15}
)";

std::string error_of(const std::string& text) {
  try {
    parse_scenario(ConfigNode::load_string(text, "s.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST(PlanningScenario, PaperScenarioIsTheReferenceScenario) {
  const Scenario sc = load_scenario(kScenarios + "paper.yaml");
  EXPECT_EQ(sc.name, "paper");
  EXPECT_EQ(sc.duration_s, 70.0);
  EXPECT_EQ(sc.control_rate_hz, 1000.0);
  EXPECT_TRUE(sc.noise.enabled);
  EXPECT_EQ(sc.noise.mean, 1e-3);
  EXPECT_EQ(sc.noise.stddev, 5e-3);
  Vec6 start;
  start << 0, 0, 1, 0, 0, 0;
  EXPECT_EQ(sc.initial_zeta, start);
  ASSERT_EQ(sc.goals.size(), 2u);
  EXPECT_EQ(sc.goals[0].start_s, 5.0);
  EXPECT_EQ(sc.goals[0].duration_s, 6.0);
  EXPECT_EQ(sc.goals[1].start_s, 60.0);
  // Goal 1 is FK of start + Δ at hover attitude: the IK gives that ζ back.
  Vec6 delta;
  delta << 0.3, 0.2, 0.2, 0.3, 0.3, -0.3;
  const ArmGeometry arm;
  const std::optional<Vec6> z1 = inverse_kinematics(arm, sc.goals[0].pose);
  const std::optional<Vec6> z2 = inverse_kinematics(arm, sc.goals[1].pose);
  ASSERT_TRUE(z1 && z2);
  EXPECT_LT((*z1 - (start + delta)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((*z2 - start).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(sc.events.size(), 5u);
  const double times[] = {15, 25, 35, 45, 55};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(sc.events[i].time_s, times[i]);
  EXPECT_EQ(sc.events[0].type, EventType::kPayloadAttach);
  EXPECT_EQ(sc.events[0].payload_kg, 0.150);
  EXPECT_EQ(sc.events[1].fault.actuator, 0);
  EXPECT_EQ(sc.events[1].fault.loss, 0.20);
  EXPECT_EQ(sc.events[2].fault.actuator, 2);
  EXPECT_EQ(sc.events[2].fault.loss, 0.30);
  EXPECT_EQ(sc.events[3].fault.actuator, 4);
  EXPECT_EQ(sc.events[3].fault.loss, 0.25);
  for (int i = 1; i <= 3; ++i) {
    EXPECT_EQ(sc.events[i].fault.ramp_s, 0.0);
    EXPECT_TRUE(std::isinf(sc.events[i].fault.duration_s));
  }
  EXPECT_EQ(sc.events[4].type, EventType::kPayloadRelease);
  EXPECT_NO_THROW(check_reachable(sc, arm));
}

TEST(PlanningScenario, EveryShippedScenarioLoadsAndIsReachable) {
  for (const char* name : {"paper.yaml", "hover.yaml", "ramped-fault.yaml"}) {
    const Scenario sc = load_scenario(kScenarios + name);
    EXPECT_NO_THROW(check_reachable(sc, ArmGeometry{})) << name;
    EXPECT_FALSE(sc.goals.empty()) << name;
  }
  const Scenario ramped = load_scenario(kScenarios + "ramped-fault.yaml");
  bool saw_ramp = false, saw_clear = false, saw_duration = false;
  for (const ScenarioEvent& e : ramped.events) {
    saw_ramp = saw_ramp || (e.type == EventType::kFault && e.fault.ramp_s > 0.0);
    saw_duration =
        saw_duration || (e.type == EventType::kFault && std::isfinite(e.fault.duration_s));
    saw_clear = saw_clear || e.type == EventType::kFaultClear;
  }
  EXPECT_TRUE(saw_ramp && saw_clear && saw_duration);
}

TEST(PlanningScenario, EventsAreSortedByTime) {
  const Scenario sc = parse_scenario(ConfigNode::load_string(kGood, "s.yaml"));
  ASSERT_EQ(sc.events.size(), 2u);
  EXPECT_EQ(sc.events[0].type, EventType::kPayloadAttach);
  EXPECT_EQ(sc.events[1].fault.ramp_s, 1.0);
  EXPECT_EQ(sc.events[1].label, "rotor2 -30% ramp");
}

TEST(PlanningScenario, BadFilesAreRefusedWithTheKeyNamed) {
  ASSERT_EQ(error_of(kGood), "");
  struct Case {
    std::string from, to, expect;
  };
  const Case cases[] = {
      {"duration_s: 20", "duration: 20", "key 'duration'"},  // unknown key (typo)
      {"duration_s: 20\n", "", "key 'duration_s': missing"},
      {"initial_zeta: [0, 0, 1, 0, 0, 0]", "initial_zeta: [0, 0, 1]", "key 'initial_zeta'"},
      {"actuator: rotor2", "actuator: rotor7", "key 'events[0].actuator': unknown actuator"},
      {"loss: 0.3", "loss: 1.3", "key 'events[0].loss'"},
      {"ramp_s: 1", "ramp_s: -1", "key 'events[0].ramp_s'"},
      {"at_s: 8", "at_s: 80", "key 'events[0].at_s'"},
      {"type: payload_attach, mass_kg: 0.15", "type: payload_attach", "key 'events[1].mass_kg'"},
      {"type: fault,", "type: explode,", "key 'events[0].type': unknown event type"},
      {"[[0, -1, 0], [0, 0, 1], [-1, 0, 0]]", "[[0, -1, 0], [0, 0, 1], [-1, 0, 0.5]]",
       "key 'goals[0].rotation': not a rotation"},
      {"[[0, -1, 0], [0, 0, 1], [-1, 0, 0]]", "[[0, -1, 0], [0, 0, 1]]", "key 'goals[0].rotation'"},
      {"    rotation: [[0, -1, 0], [0, 0, 1], [-1, 0, 0]]\n", "",
       "key 'goals[0].rotation': give exactly one"},
      {"duration_s: 3", "duration_s: 0", "key 'goals[0].duration_s'"},
      {"position: [0, 0, 0.72]", "position: [0, 0, nan]", "key 'goals[0].position'"},
      {"std: 5.0e-3", "std: -1", "key 'noise.std'"},
      {"name: t\n", "", "key 'name': missing"},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of(replace(kGood, c.from, c.to));
    EXPECT_NE(msg.find("s.yaml: "), std::string::npos) << c.to << " -> " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.to << " -> " << msg;
  }
  // Goals out of order.
  const std::string unordered = replace(kGood, "events:", R"(  - start_s: 1
    duration_s: 1
    position: [0, 0, 0.72]
    zyx_rad: [0, 0.3, 0]
events:)");
  EXPECT_NE(error_of(unordered).find("key 'goals[1].start_s': goals must be in order"),
            std::string::npos)
      << error_of(unordered);
}

TEST(PlanningScenario, UnreachableGoalIsRefusedWithTheGoalNamed) {
  // x_e horizontal with link 1 horizontal: R_e third row (0, 0, ±1) → cos θ1 = 0.
  const std::string text =
      replace(kGood, "[[0, -1, 0], [0, 0, 1], [-1, 0, 0]]", "[[0, -1, 0], [-1, 0, 0], [0, 0, -1]]");
  const Scenario sc = parse_scenario(ConfigNode::load_string(text, "s.yaml"));
  try {
    check_reachable(sc, ArmGeometry{});
    FAIL() << "singular goal accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'goals[0]'"), std::string::npos) << e.what();
  }
}

TEST(PlanningScenario, MissingFileIsRefused) {
  EXPECT_THROW(load_scenario(kScenarios + "no-such-scenario.yaml"), ConfigError);
}
