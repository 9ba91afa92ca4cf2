// Estimators (docs/control.md §2.1, §7): the paper's pseudo-derivative and the per-axis
// Kalman filter with known input and a disturbance state.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amsys/estimation/estimator.hpp"

using namespace amsys::estimation;
using amsys::model::Vec8;

namespace {

EstimatorConfig lpf_config() {
  EstimatorConfig c;
  c.kind = EstimatorKind::kLpf;
  c.lpf_cutoff = Vec8::Constant(100.0);  // Table 1 g_v
  return c;
}

// Kalman filter tuned like the `tuned` profile: poles near 30 rad/s for x y z ψ, 60 rad/s for
// θ φ and the joints, R = (5e-3)^2.
EstimatorConfig kf_config() {
  EstimatorConfig c;
  c.kind = EstimatorKind::kKf;
  c.kf_inertia << 1.2, 1.2, 1.2, 0.0216, 0.0163, 0.0163, 0.0035, 0.0011;
  c.kf_accel_noise = Vec8::Zero();
  c.kf_disturbance_noise << 4.0, 4.0, 4.0, 4.0, 30.0, 30.0, 30.0, 30.0;
  c.kf_measurement_std = Vec8::Constant(5e-3);
  return c;
}

double std_of(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double var = 0.0;
  for (double x : v) var += (x - mean) * (x - mean);
  return std::sqrt(var / static_cast<double>(v.size()));
}

}  // namespace

TEST(Estimator, KindNamesRoundTripAndUnknownRefused) {
  EXPECT_EQ(parse_estimator_kind("lpf"), EstimatorKind::kLpf);
  EXPECT_EQ(parse_estimator_kind("kf"), EstimatorKind::kKf);
  EXPECT_EQ(to_string(EstimatorKind::kKf), "kf");
  EXPECT_THROW(parse_estimator_kind("ekf"), std::invalid_argument);
}

TEST(Estimator, PseudoDerivativeRecoversARampVelocity) {
  Estimator est(lpf_config());
  est.reset(Vec8::Zero(), Vec8::Zero());
  const Vec8 v = Vec8::LinSpaced(8, -1.0, 2.0);
  for (int k = 1; k <= 200; ++k) est.update(v * (k * 1e-3), Vec8::Zero());
  // After 20 time constants of 1/g_v the pseudo-derivative equals the slope (one-sample lag of
  // the exact ZOH filter leaves a relative error of about g_v Ts / 2).
  EXPECT_LT((est.estimate().qd - v).cwiseAbs().maxCoeff(), 0.06 * v.cwiseAbs().maxCoeff());
  EXPECT_EQ(est.estimate().q, v * 0.2);
}

TEST(Estimator, KalmanWithKnownInputTracksADoubleIntegratorWithUnknownDisturbance) {
  const EstimatorConfig c = kf_config();
  Estimator est(c);
  const double ts = c.period_s;
  Vec8 q = Vec8::Zero(), qd = Vec8::Zero();
  Vec8 tau_hover = c.kf_inertia * 2.0;       // a constant known force...
  const Vec8 d_true = Vec8::Constant(-2.0);  // ...balanced by an unknown disturbance
  est.reset(q, tau_hover);
  for (int k = 1; k <= 3000; ++k) {
    const double t = k * ts;
    // A known sinusoidal force on top; the truth integrates q̈ = τ/m + d exactly (ZOH).
    const Vec8 tau = tau_hover + c.kf_inertia * std::sin(3.0 * t);
    const Vec8 acc = tau.cwiseQuotient(c.kf_inertia) + d_true;
    q += qd * ts + 0.5 * acc * ts * ts;
    qd += acc * ts;
    est.update(q, tau);
  }
  EXPECT_LT((est.estimate().qd - qd).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((est.estimate().q - q).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Estimator, KalmanVelocityNoiseOnThePaperNoiseIsFarBelowThePseudoDerivative) {
  // Paper noise: N(1e-3, (5e-3)^2) on every 1 kHz sample, vehicle at rest.
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(1e-3, 5e-3);
  Estimator lpf(lpf_config());
  Estimator kf(kf_config());
  const Vec8 tau0 = Vec8::Zero();
  lpf.reset(Vec8::Zero(), tau0);
  kf.reset(Vec8::Zero(), tau0);
  std::vector<double> lpf_v, kf_v;
  for (int k = 0; k < 20000; ++k) {
    Vec8 y;
    for (int i = 0; i < 8; ++i) y(i) = noise(rng);
    lpf.update(y, tau0);
    kf.update(y, tau0);
    if (k > 2000) {
      lpf_v.push_back(lpf.estimate().qd(0));  // x (30 rad/s filter)
      kf_v.push_back(kf.estimate().qd(0));
    }
  }
  const double s_lpf = std_of(lpf_v);
  const double s_kf = std_of(kf_v);
  RecordProperty("lpf_velocity_noise_std", std::to_string(s_lpf));
  RecordProperty("kf_velocity_noise_std", std::to_string(s_kf));
  RecordProperty("ratio", std::to_string(s_lpf / s_kf));
  // docs/control.md §4: the 100 rad/s pseudo-derivative turns the noise into about 0.5 m/s.
  EXPECT_NEAR(s_lpf, 0.5, 0.05);
  EXPECT_GT(s_lpf / s_kf, 10.0) << "lpf " << s_lpf << " kf " << s_kf;
  std::printf("velocity noise std on x: lpf %.4f m/s, kf %.4f m/s, ratio %.1f\n", s_lpf, s_kf,
              s_lpf / s_kf);
}

TEST(Estimator, KalmanErrorPolesFollowTheNoiseTuning) {
  const EstimatorConfig c = kf_config();
  const KalmanAxis x = design_kalman_axis(c.kf_inertia(0), 0.0, 4.0, 5e-3, 1e-3);
  const KalmanAxis th = design_kalman_axis(c.kf_inertia(4), 0.0, 30.0, 5e-3, 1e-3);
  // Natural frequencies |ln z| / Ts of the three error poles.
  for (const auto& p : x.error_poles_s) {
    EXPECT_GT(std::abs(p), 20.0);
    EXPECT_LT(std::abs(p), 45.0);
    EXPECT_LT(p.real(), 0.0);
  }
  for (const auto& p : th.error_poles_s) {
    EXPECT_GT(std::abs(p), 40.0);
    EXPECT_LT(std::abs(p), 90.0);
  }
  for (double m : x.error_pole_magnitudes) EXPECT_LT(m, 1.0);
}

TEST(Estimator, MeasurementBiasIsRemoved) {
  EstimatorConfig c = lpf_config();
  c.measurement_bias = Vec8::Constant(1e-3);
  Estimator est(c);
  est.reset(Vec8::Zero(), Vec8::Zero());
  est.update(Vec8::Constant(1e-3), Vec8::Zero());
  EXPECT_LT(est.estimate().q.cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Estimator, InvalidConfigRefused) {
  EstimatorConfig c = kf_config();
  c.kf_inertia(3) = 0.0;
  EXPECT_THROW(Estimator{c}, std::invalid_argument);
  EstimatorConfig l = lpf_config();
  l.lpf_cutoff(0) = -1.0;
  EXPECT_THROW(Estimator{l}, std::invalid_argument);
}

TEST(Estimator, KalmanStartFromOneNoisySampleIsNotReadAsMotion) {
  // Reset at the first noisy sample: the time-varying start (P0 = diag(R, 0, 0)) averages the
  // first samples; a steady-state gain from the start would read their scatter as velocity.
  const EstimatorConfig c = kf_config();
  double worst_tv = 0.0, worst_ss = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 5e-3);
    Estimator tv(c);
    Vec8 y0;
    for (int i = 0; i < 8; ++i) y0(i) = noise(rng);
    tv.reset(y0, Vec8::Zero());
    EXPECT_TRUE(tv.in_transient());
    // Reference: the same filter with its steady-state gain from the first sample on.
    Estimator ss(c);
    ss.reset(y0, Vec8::Zero());
    Eigen::Matrix<double, 3, 8> x = Eigen::Matrix<double, 3, 8>::Zero();
    x.row(0) = y0.transpose();
    for (int k = 0; k < 600; ++k) {
      Vec8 y;
      for (int i = 0; i < 8; ++i) y(i) = noise(rng);
      tv.update(y, Vec8::Zero());
      for (int i = 0; i < 8; ++i) {
        const KalmanAxis& ax = ss.kalman_axis(i);
        const Eigen::Vector3d xm = ax.phi * x.col(i);
        x.col(i) = xm + ax.gain * (y(i) - xm(0));
      }
      worst_tv = std::max(worst_tv, tv.estimate().qd.head<4>().cwiseAbs().maxCoeff());
      worst_ss = std::max(worst_ss, x.row(1).head<4>().cwiseAbs().maxCoeff());
    }
    EXPECT_FALSE(tv.in_transient()) << "gain still converging after 0.6 s";
  }
  EXPECT_LT(worst_tv, 0.5 * worst_ss) << "time-varying " << worst_tv << " steady " << worst_ss;
  std::printf("worst start-up velocity over 20 seeds: time-varying %.4f, steady-state gain %.4f\n",
              worst_tv, worst_ss);
}
