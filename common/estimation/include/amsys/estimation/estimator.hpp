#pragma once

#include <Eigen/Core>
#include <array>
#include <complex>
#include <string>

#include "amsys/model/types.hpp"

// State estimators that turn noisy measured q into (q̂, q̇̂) for the controller
// (docs/control.md §2.1). Both kinds share one interface so that a profile selects them:
//   lpf: the paper's pseudo-derivative q̇̂ = g_v s/(s + g_v) q, q̂ = q (g_v = 100 rad/s);
//   kf:  a steady-state Kalman filter per axis on [q, q̇, d] that uses the known input
//        (the generalized force of the last applied command divided by a nominal rigid-body
//        inertia) and a random-walk disturbance d that absorbs gravity, coupling and faults.
// Fixed-size state, no heap allocation in update().
namespace amsys::estimation {

enum class EstimatorKind { kLpf, kKf };

// "lpf" / "kf"; throws std::invalid_argument for anything else.
EstimatorKind parse_estimator_kind(const std::string& name);
std::string to_string(EstimatorKind kind);

struct EstimatorConfig {
  EstimatorKind kind = EstimatorKind::kLpf;
  double period_s = 1e-3;  // sample time Ts of the measurements
  // Subtracted from every measurement before use: a calibrated sensor offset (0 = none).
  model::Vec8 measurement_bias = model::Vec8::Zero();

  // lpf: velocity-filter cut-off g_v per axis, rad/s.
  model::Vec8 lpf_cutoff = model::Vec8::Constant(100.0);

  // kf: q̈ = τ / m + d + w_a,  ḋ = w_d,  y = q + v.
  model::Vec8 kf_inertia = model::Vec8::Ones();                  // m: nominal rigid-body diag M(q0)
  model::Vec8 kf_accel_noise = model::Vec8::Ones();              // √PSD of w_a, (m/s²)/√Hz
  model::Vec8 kf_disturbance_noise = model::Vec8::Ones();        // √PSD of w_d, (m/s³)/√Hz
  model::Vec8 kf_measurement_std = model::Vec8::Constant(5e-3);  // std of v per sample
};

// Throws std::invalid_argument naming the bad field.
void validate_estimator_config(const EstimatorConfig& c);

struct StateEstimate {
  model::Vec8 q = model::Vec8::Zero();
  model::Vec8 qd = model::Vec8::Zero();
};

// Discrete model and steady-state gain of one Kalman axis (exposed for design reports/tests).
struct KalmanAxis {
  Eigen::Matrix3d phi;                          // e^{A Ts}
  Eigen::Vector3d gamma;                        // ∫ e^{A s} ds B / m  (input: generalized force)
  Eigen::Vector3d gain;                         // steady-state Kalman gain (measurement update)
  Eigen::Matrix3d covariance;                   // steady-state a-posteriori covariance
  Eigen::Matrix3d process_covariance;           // discrete Q_d (Van Loan)
  double measurement_variance = 0.0;            // R
  std::array<double, 3> error_pole_magnitudes;  // |z| of eig((I - K H) Φ), ascending
  // Continuous equivalents s = ln(z) / Ts of the error poles, sorted by |s| (rad/s).
  std::array<std::complex<double>, 3> error_poles_s;
};
KalmanAxis design_kalman_axis(double inertia, double accel_noise, double disturbance_noise,
                              double measurement_std, double period_s);

class Estimator {
 public:
  Estimator() = default;
  explicit Estimator(const EstimatorConfig& config);

  // Starts at rest at q0 with tau0 the generalized force applied now (kf: d0 = -tau0 / m, so
  // the model predicts no acceleration at hover). The Kalman filter then starts from the
  // covariance diag(R, 0, 0) — at rest in equilibrium, only the position known from one noisy
  // sample — and runs the time-varying Riccati recursion until its gain has reached the steady
  // state, so that the first noisy samples are averaged instead of being read as motion.
  void reset(const model::Vec8& q0, const model::Vec8& tau0);

  // One sample. tau_applied_last = nominal B(q̂) · u of the last applied command (8).
  const StateEstimate& update(const model::Vec8& q_measured, const model::Vec8& tau_applied_last);

  const StateEstimate& estimate() const { return estimate_; }
  const EstimatorConfig& config() const { return config_; }
  const KalmanAxis& kalman_axis(int i) const { return kalman_[static_cast<std::size_t>(i)]; }
  // kf: the disturbance state d per axis (acceleration units); lpf: zero.
  model::Vec8 disturbance() const;
  bool initialized() const { return initialized_; }
  // kf: true while the time-varying gain has not yet reached the steady state.
  bool in_transient() const { return transient_; }

 private:
  EstimatorConfig config_;
  std::array<KalmanAxis, 8> kalman_{};
  model::Vec8 lpf_a_ = model::Vec8::Zero();  // e^{-g_v Ts}
  // lpf: w = g_v/(s + g_v) q and the previous measurement; kf: x = [q, q̇, d] per axis.
  model::Vec8 w_ = model::Vec8::Zero();
  model::Vec8 q_prev_ = model::Vec8::Zero();
  Eigen::Matrix<double, 3, 8> x_ = Eigen::Matrix<double, 3, 8>::Zero();
  std::array<Eigen::Matrix3d, 8> p_{};  // covariance while the gain is still converging
  bool transient_ = false;
  StateEstimate estimate_;
  bool initialized_ = false;
};

}  // namespace amsys::estimation
