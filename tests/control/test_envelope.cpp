// The fault envelope's parts (common/sim/envelope): the hover-trim feasibility boundary against
// its closed form, and a CI-sized sweep through the real closed loop.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "amsys/control/profile.hpp"
#include "amsys/model/dynamics.hpp"
#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/sim/envelope.hpp"
#include "amsys/sim/runner.hpp"

using namespace amsys;

namespace {

const std::string kRoot = AMSYS_SOURCE_DIR;

model::Vec8 hover_q() {
  model::Vec8 q = model::Vec8::Zero();
  q[model::kZ] = 1.0;
  return q;
}

}  // namespace

TEST(Envelope, RotorBoundaryWithTheArmHangingIsTheClosedForm) {
  // Level, arm hanging: every rotor carries a quarter of the weight, so the faulty one needs
  // W / 4 / (1 - loss) <= F_max, i.e. loss <= 1 - W / (4 F_max).
  const model::VehicleParams& v = model::default_vehicle_params();
  const model::Vec6 lo = sim::ScenarioRunner::controller_u_min();
  const model::Vec6 hi = sim::ScenarioRunner::controller_u_max();
  for (const bool payload : {false, true}) {
    const double w = model::total_mass(v, payload) * v.g;
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(sim::max_feasible_loss(v, j, payload, hover_q(), lo, hi), 1.0 - w / (4 * hi[j]),
                  2e-4)
          << "rotor " << j + 1 << " payload " << payload;
      EXPECT_NEAR(sim::max_feasible_loss(v, j, payload, hover_q(), v.u_min, v.u_max),
                  1.0 - w / (4 * v.u_max[j]), 2e-4);
    }
    // The hanging arm needs no joint torque: any loss short of 100 % leaves a trim.
    EXPECT_EQ(sim::max_feasible_loss(v, 4, payload, hover_q(), lo, hi), 1.0);
  }
}

TEST(Envelope, RaisedArmNeedsJointTorqueAndMovesTheRotorBoundary) {
  const model::VehicleParams& v = model::default_vehicle_params();
  model::Vec8 q = hover_q();
  q[model::kTheta1] = 0.9;  // link 1 raised: gravity torque on joint 1, CoM off the centre
  const model::Vec6 lo = sim::ScenarioRunner::controller_u_min();
  const model::Vec6 hi = sim::ScenarioRunner::controller_u_max();
  const double joint = sim::max_feasible_loss(v, 4, true, q, lo, hi);
  const double g1 = std::abs(model::gravity_vector(v, q, true)[model::kTheta1]);
  EXPECT_NEAR(joint, 1.0 - g1 / (v.ktau[0] * hi[4]), 2e-4);
  EXPECT_LT(joint, 1.0);
  // The rotors on the side the arm leans to carry more: their boundary is lower than the others'.
  double smallest = 1.0, largest = 0.0;
  for (int j = 0; j < 4; ++j) {
    const double b = sim::max_feasible_loss(v, j, true, q, lo, hi);
    smallest = std::min(smallest, b);
    largest = std::max(largest, b);
  }
  EXPECT_GT(largest - smallest, 0.01);
}

TEST(Envelope, CiSizedSweepRunsEveryPointAndJudgesThem) {
  planning::Scenario base = planning::load_scenario(kRoot + "/deploy/scenarios/envelope.yaml");
  base.duration_s = 12.0;
  const control::ControllerProfile profile =
      control::load_controller_profile(kRoot + "/deploy/config/controller.yaml", "tuned");
  sim::EnvelopeAxes axes;
  axes.losses = {0.0, 0.2, 0.75};  // none, tolerated, beyond any hover trim within 6 N
  axes.actuators = {0};
  axes.onsets_s = {9.0};
  axes.vehicles = {""};
  axes.seeds = {1};
  std::size_t calls = 0;
  const auto points = sim::run_envelope(base, model::default_vehicle_params(), profile, axes, {}, 2,
                                        [&](std::size_t) { ++calls; });
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(calls, 3u);
  std::set<double> losses;
  for (const sim::EnvelopePoint& p : points) losses.insert(p.loss);
  EXPECT_EQ(losses.size(), 3u);
  for (const sim::EnvelopePoint& p : points) {
    if (p.loss == 0.0) {
      EXPECT_TRUE(p.holds);
    }
    if (p.loss == 0.2) {
      EXPECT_TRUE(p.holds) << "back within 1 cm after " << p.back_within_1cm_s.value_or(-1);
      EXPECT_GT(p.peak_moving_rms_m, 0.0);
    }
    if (p.loss == 0.75) {
      EXPECT_FALSE(p.holds);
    }
  }
  const nlohmann::json j = sim::envelope_json(points);
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[0]["actuator"], "rotor1");
  EXPECT_TRUE(j[0].contains("back_within_1cm_s"));
}
