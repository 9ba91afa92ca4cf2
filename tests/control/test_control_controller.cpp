// The controller as a whole: eq. (16)/(17) at hover, bumpless start, actuator limits inside the
// MPC, passive fault tolerance in a short in-process loop, and the shipped profiles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <Eigen/SVD>

#include "amsys/control/allocation.hpp"
#include "amsys/control/controller.hpp"
#include "amsys/control/profile.hpp"
#include "amsys/model/dynamics.hpp"
#include "amsys/model/plant.hpp"
#include "amsys/util/errors.hpp"

using namespace amsys;
using namespace amsys::control;
using model::Vec6;
using model::Vec8;

namespace {

const std::string kControllerFile = AMSYS_CONTROLLER_YAML;

Vec8 hover_q() {
  return (Vec8() << 0, 0, 1, 0, 0, 0, 0, 0).finished();
}

ControllerInput hold_input(const Vec8& q_measured, const Vec8& q_ref, double t) {
  ControllerInput in;
  in.t = t;
  in.q_measured = q_measured;
  in.zeta_ref << q_ref(0), q_ref(1), q_ref(2), q_ref(3), q_ref(6), q_ref(7);
  return in;
}

struct LoopResult {
  double max_position_error = 0.0;  // body position, m
  double final_position_error = 0.0;
  std::uint64_t guard_clips = 0;
  long steps_with_active = 0;
  double u_min_seen = 1e9, u_max_seen = -1e9;  // rotor thrusts sent, N
};

// Closed loop with the model's plant core, no noise: controller given only the nominal vehicle.
LoopResult run_loop(const ControllerProfile& profile, double duration_s, const Vec8& q_ref,
                    const model::FaultSpec* fault, bool noise = false) {
  const model::VehicleParams& v = model::default_vehicle_params();
  model::PlantOptions po;
  po.noise = noise;
  po.dt = profile.period_s;
  model::PlantCore plant(v, po);
  if (fault != nullptr) plant.inject_fault(*fault);
  Controller ctl(profile, v);
  LoopResult r;
  const int steps = static_cast<int>(std::lround(duration_s / profile.period_s));
  for (int k = 0; k < steps; ++k) {
    const model::PlantSample& y = plant.last();
    const ControllerOutput& out = ctl.step(hold_input(y.q_measured, q_ref, y.t));
    r.steps_with_active += out.active_constraints > 0 ? 1 : 0;
    r.u_min_seen = std::min(r.u_min_seen, out.u.head<4>().minCoeff());
    r.u_max_seen = std::max(r.u_max_seen, out.u.head<4>().maxCoeff());
    const model::PlantSample& n = plant.step(out.u);
    const double e = (n.q_true.head<3>() - q_ref.head<3>()).norm();
    r.max_position_error = std::max(r.max_position_error, e);
    r.final_position_error = e;
    r.guard_clips = out.clip_count;
  }
  return r;
}

}  // namespace

TEST(Allocation, MixerReturnsQuarterWeightPerRotorAndNoJointTorqueAtHover) {
  const model::VehicleParams& v = model::default_vehicle_params();
  const Vec8 q = hover_q();
  const Allocation a = make_allocation(model::input_matrix(v, q));
  for (bool payload : {false, true}) {
    const Vec6 u = allocate(a, model::gravity_vector(v, q, payload));
    const double expected = model::total_mass(v, payload) * v.g / 4.0;
    EXPECT_NEAR(expected, payload ? 3.311 : 2.943, 5e-4);  // docs/model.md §13, docs/control.md §1
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(u(j), expected, 1e-9) << "rotor " << j;
    EXPECT_NEAR(u(4), 0.0, 1e-12);
    EXPECT_NEAR(u(5), 0.0, 1e-12);
  }
  // cond(B6) = 62.5 for the proposed geometry (docs/model.md §7.2).
  Eigen::Matrix<double, 6, 6> b6 = model::input_matrix(v, q).bottomRows<6>();
  Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(b6);
  EXPECT_NEAR(svd.singularValues()(0) / svd.singularValues()(5), 62.5, 0.1);
}

TEST(Allocation, MixerInvertsTheNominalInputMatrixAtATiltedAttitude) {
  const model::VehicleParams& v = model::default_vehicle_params();
  Vec8 q;
  q << 0.1, -0.2, 1.0, 0.4, 0.15, -0.1, 0.3, -0.5;
  const model::Mat86 b = model::input_matrix(v, q);
  const Vec6 u_true = (Vec6() << 2.5, 3.1, 2.9, 3.4, 0.2, -0.1).finished();
  const Vec8 tau = b * u_true;
  EXPECT_LT((allocate(make_allocation(b), tau) - u_true).norm(), 1e-12);  // eq. (17)
}

TEST(AttitudeReference, SmallAngleFormIsEq16AndAgreesWithTheExactOneForSmallForces) {
  const double fz = 11.772;
  for (double psi : {0.0, 0.7, -2.0}) {
    const double fx = 0.3, fy = -0.2;
    const AttitudeReference s =
        attitude_reference(fx, fy, fz, psi, AttitudeReferenceMode::kSmallAngle);
    EXPECT_NEAR(s.theta, (std::cos(psi) * fx + std::sin(psi) * fy) / fz, 1e-15);
    EXPECT_NEAR(s.phi, (std::sin(psi) * fx - std::cos(psi) * fy) / fz, 1e-15);
    const AttitudeReference e = attitude_reference(fx, fy, fz, psi, AttitudeReferenceMode::kExact);
    EXPECT_NEAR(s.theta, e.theta, 1e-3);
    EXPECT_NEAR(s.phi, e.phi, 1e-3);
    // The exact form gives the thrust direction of R_b e3 for that attitude (docs/control.md §2.5).
    const double cp = std::cos(psi), sp = std::sin(psi), ct = std::cos(e.theta),
                 st = std::sin(e.theta), cf = std::cos(e.phi), sf = std::sin(e.phi);
    const Eigen::Vector3d dir(cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf);
    EXPECT_LT((dir - Eigen::Vector3d(fx, fy, fz).normalized()).norm(), 1e-12);
  }
}

TEST(Controller, StartsBumplessAtHoverAndHoldsTheHoverInputs) {
  const ControllerProfile p = load_controller_profile(kControllerFile, "tuned");
  Controller ctl(p, model::default_vehicle_params());
  const Vec8 q0 = hover_q();
  // The tuned estimator removes the paper's noise mean: feed it q0 + bias so it sees q0.
  const Vec8 meas = q0 + p.estimator.measurement_bias;
  ctl.reset(q0);
  const Vec6 hover = model::hover_inputs(model::default_vehicle_params(), false);
  for (int k = 0; k < 200; ++k) {
    const ControllerOutput& o = ctl.step(hold_input(meas, q0, k * 1e-3));
    ASSERT_LT((o.u - hover).cwiseAbs().maxCoeff(), 1e-9) << "step " << k;
    EXPECT_EQ(o.active_constraints, 0);
    EXPECT_FALSE(o.clipped);
  }
  EXPECT_LT(ctl.output().qdd_des.cwiseAbs().maxCoeff(), 1e-9);
}

// docs/control.md §9.5: a heading reference whole turns away from the estimated heading is
// flown as its nearest equivalent (a heading given up for turns is not unwound on its return);
// within half a turn the reference is taken as it is.
TEST(Controller, HeadingReferenceWholeTurnsAwayIsTakenTheShortWayRound) {
  const ControllerProfile p = load_controller_profile(kControllerFile, "tuned");
  const Vec8 meas = hover_q() + p.estimator.measurement_bias;
  Controller near(p, model::default_vehicle_params()), turns(p, model::default_vehicle_params());
  Controller half(p, model::default_vehicle_params());
  near.reset(hover_q());
  turns.reset(hover_q());
  half.reset(hover_q());
  Vec8 ref = hover_q();
  ref(model::kPsi) = 0.2;  // 0.2 rad to turn
  Vec8 ref_turns = ref;
  ref_turns(model::kPsi) += 2.0 * std::numbers::pi * 3.0;
  Vec8 ref_other_way = ref;
  ref_other_way(model::kPsi) = 0.2 - 2.0 * std::numbers::pi;  // the long way round: not taken
  double max_yaw_torque = 0.0;
  for (int k = 0; k < 100; ++k) {
    const ControllerOutput& a = near.step(hold_input(meas, ref, k * 1e-3));
    const ControllerOutput& b = turns.step(hold_input(meas, ref_turns, k * 1e-3));
    const ControllerOutput& c = half.step(hold_input(meas, ref_other_way, k * 1e-3));
    ASSERT_LT((a.u - b.u).cwiseAbs().maxCoeff(), 1e-9) << "step " << k;
    ASSERT_LT((a.u - c.u).cwiseAbs().maxCoeff(), 1e-9) << "step " << k;
    max_yaw_torque = std::max(max_yaw_torque, std::abs(a.tau_des(model::kPsi)));
  }
  EXPECT_GT(max_yaw_torque, 1e-3) << "the 0.2 rad are turned";
  EXPECT_LT(max_yaw_torque, 0.1) << "and not three turns";
}

TEST(Controller, HoldsHoverWhenRotor2Loses30Percent) {
  const ControllerProfile p = load_controller_profile(kControllerFile, "tuned");
  model::FaultSpec f;
  f.actuator = model::Actuator::rotor2;
  f.loss = 0.3;
  f.start_s = 1.0;
  const LoopResult r = run_loop(p, 4.0, hover_q(), &f);
  // The controller knows only the nominal rotor: the DOb absorbs the loss (passive FTC).
  EXPECT_LT(r.max_position_error, 0.02);
  EXPECT_LT(r.final_position_error, 2e-3);
  EXPECT_EQ(r.guard_clips, 0u);
  EXPECT_GE(r.u_min_seen, 0.0);
  EXPECT_LE(r.u_max_seen, 6.0);
}

TEST(Controller, ActuatorLimitsActInsideTheMpcAndSpareTheLastGuard) {
  // A 1.5 m step up in z asks for far more than 6 N per rotor: the z QP must bound the thrust.
  ControllerProfile p = load_controller_profile(kControllerFile, "tuned");
  Vec8 target = hover_q();
  target(2) += 1.5;
  const LoopResult constrained = run_loop(p, 3.0, target, nullptr);
  p.constraints.enabled = false;
  const LoopResult clipped = run_loop(p, 3.0, target, nullptr);
  EXPECT_GT(constrained.steps_with_active, 20);
  EXPECT_EQ(clipped.steps_with_active, 0);
  // Without the constraints the mixer output saturates and only the last guard holds it.
  EXPECT_GT(clipped.guard_clips, 10u * std::max<std::uint64_t>(1, constrained.guard_clips));
  EXPECT_LE(constrained.u_max_seen, 6.0);
  EXPECT_GE(constrained.u_min_seen, 0.0);
  EXPECT_LT(constrained.final_position_error, 0.2);  // on its way up, not lost
}

TEST(Controller, ReportsQpWorkPerStep) {
  ControllerProfile p = load_controller_profile(kControllerFile, "tuned");
  Controller ctl(p, model::default_vehicle_params());
  ctl.reset(hover_q());
  Vec8 far = hover_q();
  far(2) += 3.0;  // unreachable in one step: the z and joint QPs engage
  far(6) = 1.0;
  const Vec8 meas = hover_q() + p.estimator.measurement_bias;
  int max_active = 0, max_iter = 0;
  for (int k = 0; k < 300; ++k) {
    const ControllerOutput& o = ctl.step(hold_input(meas, far, k * 1e-3));
    max_active = std::max(max_active, o.active_constraints);
    max_iter = std::max(max_iter, o.qp_iterations);
    ASSERT_GE(o.qp_iterations, o.active_constraints > 0 ? 1 : 0);
  }
  EXPECT_GT(max_active, 0);
  EXPECT_GT(max_iter, 0);
}

TEST(ControllerProfiles, ShippedFileHasThePaperTable1AndTheTwoRedesigns) {
  const std::vector<std::string> names = list_controller_profiles(kControllerFile);
  for (const char* n : {"paper", "paper-stable", "tuned"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  EXPECT_STREQ(kDefaultProfile, "tuned");
  const ControllerProfile paper = load_controller_profile(kControllerFile, "paper");
  const double mn[8] = {1.2, 1.2, 2, 0.5, 0.5, 0.5, 0.005, 0.005};
  const double g[8] = {2.4, 2.4, 14.5, 0.695, 1.3, 0.76, 19.5, 4.5};
  for (int i = 0; i < 8; ++i) {
    const AxisTuning& a = paper.axes[static_cast<std::size_t>(i)];
    const bool sigma = i == model::kTheta || i == model::kPhi;
    EXPECT_EQ(a.nominal_inertia, mn[i]) << axis_name(i);
    EXPECT_EQ(a.dob_bandwidth, g[i]) << axis_name(i);
    EXPECT_EQ(a.mpc.pole, 0.6);
    EXPECT_EQ(a.mpc.terms, 6);
    EXPECT_EQ(a.mpc.horizon_s, 70.0);
    EXPECT_EQ(a.mpc.alpha, sigma ? 15.0 : 10.0);
    EXPECT_EQ(a.mpc.beta, sigma ? 10.0 : 5.0);
  }
  EXPECT_EQ(paper.estimator.kind, estimation::EstimatorKind::kLpf);
  EXPECT_EQ(paper.estimator.lpf_cutoff, Vec8::Constant(100.0));
  EXPECT_FALSE(paper.feedforward);
  EXPECT_EQ(paper.constraints.u_max, (Vec6() << 6, 6, 6, 6, 0.7, 0.4).finished());
  EXPECT_EQ(paper.constraints.u_min, (Vec6() << 0, 0, 0, 0, -0.7, -0.4).finished());
  // paper-stable changes only the x and y MPC designs.
  const ControllerProfile ps = load_controller_profile(kControllerFile, "paper-stable");
  for (int i = 0; i < 8; ++i) {
    const AxisTuning& a = ps.axes[static_cast<std::size_t>(i)];
    const AxisTuning& b = paper.axes[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.nominal_inertia, b.nominal_inertia);
    EXPECT_EQ(a.dob_bandwidth, b.dob_bandwidth);
    if (i == model::kX || i == model::kY) {
      EXPECT_LT(a.mpc.beta, b.mpc.beta);
    } else {
      EXPECT_EQ(a.mpc.beta, b.mpc.beta);
      EXPECT_EQ(a.mpc.pole, b.mpc.pole);
    }
  }
  const ControllerProfile tuned = load_controller_profile(kControllerFile, "tuned");
  EXPECT_EQ(tuned.estimator.kind, estimation::EstimatorKind::kKf);
  EXPECT_TRUE(tuned.feedforward);
  // Every tuned axis that departs from p = 0.6 uses the LQR-matched pole p = α + 2β.
  for (const AxisTuning& a : tuned.axes) {
    if (a.mpc.pole != 0.6) {
      EXPECT_DOUBLE_EQ(a.mpc.pole, a.mpc.alpha + 2.0 * a.mpc.beta);
    }
  }
}

namespace {

// A minimal valid file built from the shipped tuned profile; `edit` replaces one line.
std::string tuned_text() {
  std::ifstream in(kControllerFile);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string error_of(const std::string& text, const std::string& profile = "tuned") {
  try {
    parse_controller_profile(text, "controller.yaml", profile);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replace_once(std::string s, const std::string& from, const std::string& to,
                         std::size_t after = 0) {
  const std::size_t at = s.find(from, after);
  if (at == std::string::npos) return s;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(ControllerProfiles, BadFilesAreRefusedWithTheKeyNamed) {
  const std::string text = tuned_text();
  const std::size_t tuned_at = text.find("  tuned:");
  ASSERT_NE(tuned_at, std::string::npos);
  ASSERT_EQ(error_of(text), "");
  // Missing key.
  EXPECT_NE(error_of(replace_once(text, "        beta:", "        betta:", tuned_at))
                .find("key 'profiles.tuned.axes.x.betta': unknown key"),
            std::string::npos);
  {
    std::string t = text;
    const std::size_t at = t.find("        alpha:", t.find("      y:", tuned_at));
    t.erase(at, t.find('\n', at) - at + 1);
    EXPECT_NE(error_of(t).find("key 'profiles.tuned.axes.y.alpha': missing"), std::string::npos)
        << error_of(t);
  }
  // Bad values.
  EXPECT_NE(
      error_of(replace_once(text, "        mn:      0.016", "        mn:      -0.016", tuned_at))
          .find("key 'profiles.tuned.axes.theta.mn': must be positive"),
      std::string::npos);
  EXPECT_NE(error_of(replace_once(text, "        terms:   6", "        terms:   17", tuned_at))
                .find("key 'profiles.tuned.axes.x.terms': must be in [1, 16]"),
            std::string::npos);
  EXPECT_NE(error_of(replace_once(text, "type: kf", "type: ukf", tuned_at))
                .find("key 'profiles.tuned.estimator.type': expected lpf or kf"),
            std::string::npos);
  EXPECT_NE(error_of(replace_once(text, "instants: [0, 0.01, 0.03]", "instants: [0.01]", tuned_at))
                .find("key 'profiles.tuned.constraints.instants': the first instant must be 0"),
            std::string::npos);
  EXPECT_NE(error_of(replace_once(text, "u_max: [6, 6, 6, 6, 0.7, 0.4]", "u_max: [6, 6, 6, 6, 0.7]",
                                  tuned_at))
                .find("key 'profiles.tuned.constraints.u_max': expected 6 numbers, got 5"),
            std::string::npos);
  EXPECT_NE(error_of(replace_once(text, "feedforward: true", "feedforward: maybe", tuned_at))
                .find("key 'profiles.tuned.feedforward': expected true or false"),
            std::string::npos);
  // Unknown profile.
  EXPECT_NE(error_of(text, "fast")
                .find("key 'profiles.fast': no such profile (known: paper, "
                      "paper-stable, tuned, robust)"),
            std::string::npos)
      << error_of(text, "fast");
  EXPECT_THROW(load_controller_profile("/nonexistent/controller.yaml", "tuned"), ConfigError);
}

TEST(ControllerDesign, EveryShippedProfileDesignsAndTheDefaultIsStableNominally) {
  for (const char* n : {"paper", "paper-stable", "tuned"}) {
    const ControllerDesign d(load_controller_profile(kControllerFile, n),
                             model::default_vehicle_params());
    for (int i = 0; i < kAxisCount; ++i) EXPECT_TRUE(d.axis(i).k_mpc.allFinite()) << n;
  }
  const ControllerDesign tuned(load_controller_profile(kControllerFile, "tuned"),
                               model::default_vehicle_params());
  for (int i = 0; i < kAxisCount; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_LT(tuned.axis(i).design.mpc_eigenvalues(j).real(), 0.0) << axis_name(i);
    }
  }
}
