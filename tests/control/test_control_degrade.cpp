// Past the feasibility boundary, degrade instead of diverging (docs/control.md §9.5): the
// allocation that gives up the yaw torque first, the closed loop with a rotor loss beyond the
// hover-trim boundary with it on and off, and the paper scenario (within the boundary) unchanged
// by it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "amsys/control/allocation.hpp"
#include "amsys/control/controller.hpp"
#include "amsys/control/profile.hpp"
#include "amsys/model/dynamics.hpp"
#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/sim/envelope.hpp"
#include "amsys/sim/runner.hpp"

using namespace amsys;

namespace {

const std::string kRoot = AMSYS_SOURCE_DIR;

control::ControllerProfile profile(const std::string& name, bool give_up_heading) {
  control::ControllerProfile p =
      control::load_controller_profile(kRoot + "/deploy/config/controller.yaml", name);
  p.degradation.give_up_heading = give_up_heading;
  return p;
}

model::Vec8 hover_q() {
  model::Vec8 q = model::Vec8::Zero();
  q[model::kZ] = 1.0;
  return q;
}

struct FaultRun {
  bool diverged = false;
  double diverged_at_s = -1.0;
  double min_authority = 1.0;
  // Largest step-to-step increase of the heading authority, apart from the steps where the
  // ramp's yaw torque would have left the rotor limits (forced_rises: the limits needed it).
  double max_authority_rise = 0.0;
  int forced_rises = 0;
  std::uint64_t degraded_steps = 0;
  double status_min_authority = 1.0;  // as ControllerStatus says it
  double max_ee_error_m = 0.0;        // after the onset
  double max_position_error_m = 0.0;  // body x, y, z against the reference, after the onset
  double max_tilt_rad = 0.0;
  double final_psi_error_rad = 0.0;
};

// deploy/scenarios/envelope.yaml (payload, the paper's first move, hover at the goal pose) with
// `loss` on rotor `rotor` at 10 s, hovering.
FaultRun run_fault(int rotor, double loss, bool give_up_heading) {
  const planning::Scenario base =
      planning::load_scenario(kRoot + "/deploy/scenarios/envelope.yaml");
  const planning::Scenario sc = sim::envelope_scenario(base, rotor, loss, 10.0);
  sim::RunOptions o;
  o.seed = 1;
  sim::ScenarioRunner runner(sc, model::default_vehicle_params(), profile("tuned", give_up_heading),
                             o);
  FaultRun r;
  double last_authority = 1.0;
  while (runner.step()) {
    const control::ControllerOutput& out = runner.controller().output();
    r.min_authority = std::min(r.min_authority, out.heading_authority);
    const double rise = out.heading_authority - last_authority;
    if (rise > 1e-3 + 1e-9) {
      // Faster than the ramp: only where the ramp's yaw torque would leave the rotor limits.
      const control::Allocation a = control::make_allocation(
          model::input_matrix(runner.controller().design().nominal_vehicle(), out.q_hat));
      const model::Vec6 u = control::allocate_with_yaw_torque(
          a, out.tau_des, (last_authority + 1e-3) * out.tau_des(model::kPsi));
      const bool needed = u.head<4>().maxCoeff() > 6.0 - 1e-9 || u.head<4>().minCoeff() < 1e-9;
      if (needed) {
        ++r.forced_rises;
      } else {
        r.max_authority_rise = std::max(r.max_authority_rise, rise);
      }
    } else {
      r.max_authority_rise = std::max(r.max_authority_rise, rise);
    }
    last_authority = out.heading_authority;
    r.degraded_steps = out.heading_degraded_count;
    const msg::ControllerStatus st = runtime::status_message(0, msg::StateEstimate{}, out, 0);
    r.status_min_authority = std::min(r.status_min_authority, st.heading_authority);
    const sim::StepRecord& rec = runner.last_record();
    if (rec.t_s > 10.0) {
      r.max_ee_error_m = std::max(r.max_ee_error_m, rec.ee_position_error_m);
      double pos = 0.0;
      for (int i = 0; i < 3; ++i) pos += std::pow(rec.q[i] - rec.reference.position[i], 2);
      r.max_position_error_m = std::max(r.max_position_error_m, std::sqrt(pos));
      r.max_tilt_rad =
          std::max({r.max_tilt_rad, std::abs(rec.q[model::kTheta]), std::abs(rec.q[model::kPhi])});
      r.final_psi_error_rad = rec.q[model::kPsi] - rec.reference.position[3];
    }
  }
  const sim::Metrics m = runner.metrics().finish(1.0);
  r.diverged = m.diverged;
  if (m.diverged_at_s) r.diverged_at_s = *m.diverged_at_s;
  std::printf(
      "[ degrade  ] rotor%d -%.0f %%, give_up_heading %d: diverged %d (at %.2f s), min authority "
      "%.3f, degraded steps %llu, max EE error %.3f m, max body position error %.3f m, max tilt "
      "%.3f rad, heading error at the end %.2f rad, largest return step %.2g, forced rises %d\n",
      rotor + 1, loss * 100, give_up_heading, r.diverged, r.diverged_at_s, r.min_authority,
      static_cast<unsigned long long>(r.degraded_steps), r.max_ee_error_m, r.max_position_error_m,
      r.max_tilt_rad, r.final_psi_error_rad, r.max_authority_rise, r.forced_rises);
  return r;
}

}  // namespace

// (c) The prioritised allocation: a request whose yaw torque drives a rotor past 6 N keeps f_z,
// τ_θ and τ_φ exactly, gets rotors within [0, 6] N, and less yaw torque than it asked for.
TEST(HeadingAllocation, GivesUpYawTorqueAndKeepsThrustAndRollPitch) {
  const model::VehicleParams& v = model::default_vehicle_params();
  const control::Allocation a = control::make_allocation(model::input_matrix(v, hover_q()));
  const Eigen::Vector4d f_min = Eigen::Vector4d::Zero(), f_max = Eigen::Vector4d::Constant(6.0);
  const double weight = model::total_mass(v, true) * v.g;
  model::Vec8 tau = model::Vec8::Zero();
  tau(model::kZ) = weight;
  tau(model::kTheta) = 0.3;
  tau(model::kPhi) = -0.2;
  // A yaw torque large enough that eq. (17) leaves the limits.
  tau(model::kPsi) = 0.0;
  for (double yaw = 0.01;; yaw *= 1.2) {
    tau(model::kPsi) = yaw;
    const model::Vec6 u = control::allocate(a, tau);
    if (u.head<4>().maxCoeff() > 6.0 || u.head<4>().minCoeff() < 0.0) break;
    ASSERT_LT(yaw, 100.0);
  }
  const Eigen::Vector4d w(tau(model::kZ), tau(model::kPsi), tau(model::kTheta), tau(model::kPhi));
  const control::HeadingChoice h = control::choose_yaw_torque(a, w, f_min, f_max, 1.0);
  EXPECT_LT(h.authority, 1.0);
  EXPECT_GE(h.authority, 0.0);
  EXPECT_LT(std::abs(h.yaw_torque), std::abs(w(1)));
  EXPECT_GE(h.yaw_torque * w(1), 0.0) << "the request's own direction is kept here";
  const model::Vec6 u = control::allocate_with_yaw_torque(a, tau, h.yaw_torque);
  EXPECT_GE(u.head<4>().minCoeff(), 0.0);
  EXPECT_LE(u.head<4>().maxCoeff(), 6.0);
  // The rotor forces make the asked f_z, τ_θ, τ_φ and the reduced τ_ψ.
  const Eigen::Vector4d made = a.rotor_block * u.head<4>();
  EXPECT_NEAR(made(0), w(0), 1e-9);
  EXPECT_NEAR(made(1), h.yaw_torque, 1e-9);
  EXPECT_NEAR(made(2), w(2), 1e-9);
  EXPECT_NEAR(made(3), w(3), 1e-9);
  // It is the largest yaw torque that fits: a little more leaves the limits.
  const model::Vec6 more = control::allocate_with_yaw_torque(a, tau, h.yaw_torque * 1.001);
  EXPECT_TRUE(more.head<4>().maxCoeff() > 6.0 || more.head<4>().minCoeff() < 0.0);
  // The cap (authority allowed this step) bounds it from above; within the limits it is kept.
  const control::HeadingChoice capped = control::choose_yaw_torque(a, w, f_min, f_max, 0.2);
  EXPECT_NEAR(capped.yaw_torque, 0.2 * w(1), 1e-12);
  EXPECT_NEAR(capped.authority, 0.2, 1e-12);
}

TEST(HeadingAllocation, WithinTheLimitsTheRequestIsKeptBitForBit) {
  const model::VehicleParams& v = model::default_vehicle_params();
  const control::Allocation a = control::make_allocation(model::input_matrix(v, hover_q()));
  model::Vec8 tau = model::gravity_vector(v, hover_q(), true);
  tau(model::kPsi) = 0.01;
  const Eigen::Vector4d w(tau(model::kZ), tau(model::kPsi), tau(model::kTheta), tau(model::kPhi));
  const control::HeadingChoice h = control::choose_yaw_torque(a, w, Eigen::Vector4d::Zero(),
                                                              Eigen::Vector4d::Constant(6.0), 1.0);
  EXPECT_EQ(h.yaw_torque, w(1));
  EXPECT_EQ(h.authority, 1.0);
  const model::Vec6 u = control::allocate_with_yaw_torque(a, tau, h.yaw_torque);
  const model::Vec6 plain = control::allocate(a, tau);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(u(i), plain(i));
}

TEST(HeadingAllocation, WhenNoYawTorqueFitsTheExcessIsTheLeast) {
  const model::VehicleParams& v = model::default_vehicle_params();
  const control::Allocation a = control::make_allocation(model::input_matrix(v, hover_q()));
  // 30 N of thrust: four rotors at most 24 N, no yaw torque fits.
  const Eigen::Vector4d w(30.0, 0.05, 0.0, 0.0);
  const Eigen::Vector4d lo = Eigen::Vector4d::Zero(), hi = Eigen::Vector4d::Constant(6.0);
  const control::HeadingChoice h = control::choose_yaw_torque(a, w, lo, hi, 1.0);
  auto excess = [&](double yaw) {
    Eigen::Vector4d ww = w;
    ww(1) = yaw;
    const Eigen::Vector4d f = a.rotor_inverse * ww;
    return std::max((f - hi).maxCoeff(), (lo - f).maxCoeff());
  };
  EXPECT_NEAR(h.yaw_torque, 0.0, 1e-6);  // symmetric: every rotor 7.5 N
  EXPECT_LE(excess(h.yaw_torque), excess(0.05) + 1e-12);
  EXPECT_LE(excess(h.yaw_torque), excess(-0.05) + 1e-12);
}

// (a) 50 % on rotor 1 at hover with the payload, past the boundary within the controller's
// limits (41 %, docs/control.md §9.4): tuned diverges without the degradation; with it, heading
// is given up, the status says so, position and end-effector stay bounded, the heading authority
// never jumps back.
TEST(HeadingDegradation, RotorLossPastTheBoundaryNoLongerDiverges) {
  const FaultRun off = run_fault(0, 0.5, false);
  EXPECT_TRUE(off.diverged) << "what the degradation is for: without it the loop diverges";
  EXPECT_EQ(off.min_authority, 1.0);
  EXPECT_EQ(off.degraded_steps, 0u);

  const FaultRun on = run_fault(0, 0.5, true);
  EXPECT_FALSE(on.diverged) << "diverged at " << on.diverged_at_s << " s";
  EXPECT_LT(on.min_authority, 0.05) << "heading given up";
  EXPECT_EQ(on.status_min_authority, on.min_authority) << "ControllerStatus says so";
  EXPECT_GT(on.degraded_steps, 1000u);
  EXPECT_LT(on.max_position_error_m, 0.3);
  EXPECT_LT(on.max_ee_error_m, 0.5);
  EXPECT_LT(on.max_tilt_rad, 0.5);
  // The authority climbs back at 1 / heading_return_s (here 1 s: 1e-3 per step), faster only
  // where the rotor limits need the yaw torque.
  EXPECT_LE(on.max_authority_rise, 1e-3 + 1e-9);
}

// (b) Within the boundary (the paper scenario: payload, 20 % and 30 % rotor faults, joint fault)
// the commands are the same, step for step and bit for bit, with the degradation on and off.
TEST(HeadingDegradation, WithinTheBoundaryThePaperScenarioIsUnchanged) {
  const planning::Scenario sc = planning::load_scenario(kRoot + "/deploy/scenarios/paper.yaml");
  for (const char* name : {"tuned", "robust"}) {
    EXPECT_TRUE(profile(name, true).degradation.give_up_heading);
    sim::RunOptions o;
    sim::ScenarioRunner with(sc, model::default_vehicle_params(), profile(name, true), o);
    sim::ScenarioRunner without(sc, model::default_vehicle_params(), profile(name, false), o);
    std::uint64_t steps = 0, differing = 0;
    double min_authority = 1.0;
    while (true) {
      const bool a = with.step(), b = without.step();
      ASSERT_EQ(a, b);
      if (!a) break;
      ++steps;
      const control::ControllerOutput& x = with.controller().output();
      const control::ControllerOutput& y = without.controller().output();
      bool same = true;
      for (int i = 0; i < 6; ++i)
        same = same && x.u(i) == y.u(i) && x.u_unclipped(i) == y.u_unclipped(i);
      differing += same ? 0 : 1;
      min_authority = std::min(min_authority, x.heading_authority);
    }
    EXPECT_GT(steps, 69000u) << name;
    EXPECT_EQ(differing, 0u) << name;
    EXPECT_EQ(min_authority, 1.0) << name;
    EXPECT_FALSE(with.metrics().diverged()) << name;
  }
}

// The shipped profiles: on in tuned and robust, absent (off) in paper and paper-stable.
TEST(HeadingDegradation, OnInTunedAndRobustOnly) {
  for (const char* n : {"tuned", "robust"}) {
    const control::ControllerProfile p =
        control::load_controller_profile(kRoot + "/deploy/config/controller.yaml", n);
    EXPECT_TRUE(p.degradation.give_up_heading) << n;
    EXPECT_GT(p.degradation.heading_return_s, 0.0) << n;
  }
  for (const char* n : {"paper", "paper-stable"}) {
    EXPECT_FALSE(control::load_controller_profile(kRoot + "/deploy/config/controller.yaml", n)
                     .degradation.give_up_heading)
        << n;
  }
}
