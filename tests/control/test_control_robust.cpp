// The `robust` profile (docs/control.md §10): the rotor lag in the MPC's design model and in the
// force fed to the estimator and the DOb, the known loop delay predicted over; and the margins
// of amsys-design with a lag and a delay (common/control/analysis).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>

#include "amsys/control/analysis.hpp"
#include "amsys/control/controller.hpp"
#include "amsys/control/laguerre_mpc.hpp"
#include "amsys/control/profile.hpp"
#include "amsys/linalg/linalg.hpp"
#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/sim/runner.hpp"

using namespace amsys;

namespace {

const std::string kRoot = AMSYS_SOURCE_DIR;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

control::ControllerProfile profile(const std::string& name) {
  return control::load_controller_profile(kRoot + "/deploy/config/controller.yaml", name);
}

// The paper scenario (noise, faults, payload) with the plant's rotors lagging 25 ms up and
// 50 ms down and 5 periods of loop delay.
sim::Metrics run_lagged(const std::string& name) {
  const planning::Scenario sc = planning::load_scenario(kRoot + "/deploy/scenarios/paper.yaml");
  sim::RunOptions o;
  o.plant_overrides.rotor_lag_ms = std::array<double, 2>{25.0, 50.0};
  o.plant_overrides.loop_delay_periods = 5;
  sim::ScenarioRunner runner(sc, model::default_vehicle_params(), profile(name), o);
  const sim::Metrics m = runner.run();
  std::printf(
      "[ metrics  ] %s, rotor lag 25/50 ms, loop delay 5: diverged=%d EE RMS %.2f mm max %.2f mm, "
      "violations %llu\n",
      name.c_str(), m.diverged, m.overall.ee_rms_m * 1e3, m.overall.ee_max_m * 1e3,
      static_cast<unsigned long long>(m.limit_violation_steps));
  return m;
}

}  // namespace

TEST(RobustProfile, HoldsThePaperScenarioWithRotorLagAndLoopDelay) {
  if (kSanitized) GTEST_SKIP() << "70 s closed loop: checked in the plain build";
  const sim::Metrics m = run_lagged("robust");
  EXPECT_FALSE(m.diverged) << m.divergence_reason;
  EXPECT_EQ(m.limit_violation_steps, 0u);
  EXPECT_LT(m.overall.ee_rms_m, 0.01);  // 5.5 mm (docs/control.md §9.2)
  EXPECT_GT(m.simulated_s, 69.9);       // the whole 70 s were flown
}

TEST(RobustProfile, TheSamePlantDefeatsTuned) {
  // What the test above guards against: the profile that is not told of the lag and the delay.
  if (kSanitized) GTEST_SKIP() << "70 s closed loop: checked in the plain build";
  EXPECT_TRUE(run_lagged("tuned").diverged);
}

TEST(RobustProfile, ReadsItsActuatorModelAndOthersHaveNone) {
  const control::ControllerProfile r = profile("robust");
  EXPECT_TRUE(r.actuator_model.any());
  EXPECT_DOUBLE_EQ(r.actuator_model.axis_lag_s(model::kTheta), r.actuator_model.rotor_lag_s);
  EXPECT_EQ(r.actuator_model.loop_delay_periods, 5);
  for (const char* n : {"paper", "paper-stable", "tuned"}) {
    EXPECT_FALSE(profile(n).actuator_model.any()) << n;
    const control::ControllerDesign d(profile(n), model::default_vehicle_params());
    for (int i = 0; i < control::kAxisCount; ++i) EXPECT_EQ(d.axis(i).states, 3) << n << i;
  }
  const control::ControllerDesign d(r, model::default_vehicle_params());
  EXPECT_EQ(d.axis(model::kTheta).states, 4);
  EXPECT_EQ(d.axis(model::kZ).states, 4);
  EXPECT_EQ(d.axis(model::kTheta1).states, 3);  // servo lag 0
}

TEST(LaggedMpc, ZeroLagIsTheThreeStateDesignAndALagGivesFourStates) {
  control::LaguerreParams p;
  p.pole = 35;
  p.alpha = 15;
  p.beta = 10;
  const control::LaguerreMpcDesign d3 = control::design_laguerre_mpc(p);
  const control::LaggedMpcDesign d0 = control::design_lagged_mpc(p, 0.0);
  ASSERT_EQ(d0.k_mpc.size(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(d0.k_mpc(i), d3.k_mpc(i), 1e-9 * std::abs(d3.k_mpc(i)));
  const control::LaggedMpcDesign d4 = control::design_lagged_mpc(p, 0.045);
  ASSERT_EQ(d4.k_mpc.size(), 4);
  // The β-prescribed degree of stability: the LQR gain of the lagged model puts every pole of
  // A - B K left of -β.
  const Eigen::VectorXcd ev = linalg::eigenvalues(d4.a - d4.b * d4.k_lqr);
  for (Eigen::Index i = 0; i < ev.size(); ++i) EXPECT_LT(ev(i).real(), -p.beta + 1e-9);
  // The nominal loop of the MPC gain (the Laguerre approximation) is stable.
  for (Eigen::Index i = 0; i < d4.mpc_eigenvalues.size(); ++i) {
    EXPECT_LT(d4.mpc_eigenvalues(i).real(), 0.0);
  }
  EXPECT_THROW(control::design_lagged_mpc(p, -1.0), std::invalid_argument);
}

TEST(ActuatorMargins, WithoutLagOrDelayTheyAreTheAxisLoopsMargins) {
  const Eigen::RowVector3d k(60, 1200, 8000);
  const Eigen::Matrix4d loop = control::axis_loop_matrix(0.0159, 0.016, 60.0, k);
  const control::LoopMargins a = control::loop_margins(loop, 1, 0.0159);
  control::AxisLoopSpec spec;
  spec.inertia = 0.0159;
  spec.nominal_inertia = 0.016;
  spec.dob_bandwidth = 60.0;
  spec.k_mpc = k;
  const control::LoopMargins b = control::axis_margins(spec);
  EXPECT_NEAR(b.gain_crossover_rad_s, a.gain_crossover_rad_s, 1e-6 * a.gain_crossover_rad_s);
  EXPECT_NEAR(b.phase_margin_deg, a.phase_margin_deg, 1e-6);
  EXPECT_NEAR(b.delay_margin_s, a.delay_margin_s, 1e-9);
}

TEST(ActuatorMargins, APlantDelayTakesItsOwnLengthOffTheDelayMargin) {
  control::AxisLoopSpec spec;
  spec.inertia = 0.0159;
  spec.nominal_inertia = 0.016;
  spec.dob_bandwidth = 60.0;
  spec.k_mpc = Eigen::RowVector3d(60, 1200, 8000);
  const control::LoopMargins a = control::axis_margins(spec);
  spec.plant_delay_s = 0.004;
  const control::LoopMargins b = control::axis_margins(spec);
  EXPECT_NEAR(b.gain_crossover_rad_s, a.gain_crossover_rad_s, 1e-6 * a.gain_crossover_rad_s);
  EXPECT_NEAR(b.delay_margin_s, a.delay_margin_s - 0.004, 1e-7);
  // A lag costs phase at the crossover too.
  spec.plant_lag_s = 0.03;
  EXPECT_LT(control::axis_margins(spec).phase_margin_deg, b.phase_margin_deg);
}

TEST(ActuatorMargins, TunedLosesTheAttitudeLoopsToTheLagAndRobustKeepsThem) {
  // The linear analysis behind docs/control.md §10.3: with the Kalman filter in the loop, the
  // plant's 50 ms braking lag and 5 periods of delay, tuned's attitude loop has no phase left;
  // robust's keeps more than 20°.
  for (const char* n : {"tuned", "robust"}) {
    const control::ControllerProfile p = profile(n);
    const control::ControllerDesign d(p, model::default_vehicle_params());
    const control::EstimatorSettings& es = p.estimator;
    const int i = model::kTheta;
    const estimation::KalmanAxis kf = estimation::design_kalman_axis(
        d.estimator_config().kf_inertia(i), es.kf_accel_noise(i), es.kf_disturbance_noise(i),
        es.kf_measurement_std(i), p.period_s);
    control::AxisLoopSpec spec;
    spec.inertia = d.rigid_body_inertia()(i);
    spec.nominal_inertia = p.axes[static_cast<std::size_t>(i)].nominal_inertia;
    spec.dob_bandwidth = p.axes[static_cast<std::size_t>(i)].dob_bandwidth;
    spec.k_mpc = d.axis(i).states == 4 ? Eigen::RowVectorXd(d.axis(i).k_mpc4)
                                       : Eigen::RowVectorXd(d.axis(i).k_mpc);
    spec.model_lag_s = p.actuator_model.axis_lag_s(i);
    spec.model_delay_s = p.actuator_model.loop_delay_periods * p.period_s;
    spec.plant_lag_s = 0.050;
    spec.plant_delay_s = 0.005;
    spec.kalman = &kf;
    spec.period_s = p.period_s;
    const control::LoopMargins m = control::axis_margins(spec);
    if (std::string(n) == "tuned") {
      EXPECT_LT(m.min_phase_margin_deg, 0.0) << n;
    } else {
      EXPECT_GT(m.min_phase_margin_deg, 20.0) << n;
    }
  }
}
