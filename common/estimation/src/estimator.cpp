#include "amsys/estimation/estimator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "amsys/linalg/linalg.hpp"

namespace amsys::estimation {

EstimatorKind parse_estimator_kind(const std::string& name) {
  if (name == "lpf") return EstimatorKind::kLpf;
  if (name == "kf") return EstimatorKind::kKf;
  throw std::invalid_argument("unknown estimator '" + name + "' (expected lpf or kf)");
}

std::string to_string(EstimatorKind kind) {
  return kind == EstimatorKind::kLpf ? "lpf" : "kf";
}

void validate_estimator_config(const EstimatorConfig& c) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("estimator: " + what); };
  if (!(c.period_s > 0.0) || !std::isfinite(c.period_s)) bad("period must be positive");
  if (!c.measurement_bias.allFinite()) bad("measurement_bias must be finite");
  for (int i = 0; i < 8; ++i) {
    if (c.kind == EstimatorKind::kLpf) {
      if (!(c.lpf_cutoff(i) > 0.0) || !std::isfinite(c.lpf_cutoff(i))) {
        bad("velocity cut-off must be positive");
      }
    } else {
      if (!(c.kf_inertia(i) > 0.0) || !std::isfinite(c.kf_inertia(i))) bad("inertia must be > 0");
      if (!(c.kf_accel_noise(i) >= 0.0) || !std::isfinite(c.kf_accel_noise(i))) {
        bad("accel_noise must not be negative");
      }
      if (!(c.kf_disturbance_noise(i) > 0.0) || !std::isfinite(c.kf_disturbance_noise(i))) {
        bad("disturbance_noise must be positive");
      }
      if (!(c.kf_measurement_std(i) > 0.0) || !std::isfinite(c.kf_measurement_std(i))) {
        bad("measurement_std must be positive");
      }
    }
  }
}

KalmanAxis design_kalman_axis(double inertia, double accel_noise, double disturbance_noise,
                              double measurement_std, double period_s) {
  KalmanAxis k;
  Eigen::Matrix3d a;
  a << 0, 1, 0,  //
      0, 0, 1,   //
      0, 0, 0;
  const Eigen::Vector3d b(0.0, 1.0 / inertia, 0.0);
  Eigen::Matrix3d gwg = Eigen::Matrix3d::Zero();  // G W G^T: w_a on q̈, w_d on ḋ
  gwg(1, 1) = accel_noise * accel_noise;
  gwg(2, 2) = disturbance_noise * disturbance_noise;

  // Van Loan: exp([-A, GWG^T; 0, A^T] Ts) gives Φ and the exact discrete process covariance.
  Eigen::Matrix<double, 6, 6> vl = Eigen::Matrix<double, 6, 6>::Zero();
  vl.topLeftCorner<3, 3>() = -a * period_s;
  vl.topRightCorner<3, 3>() = gwg * period_s;
  vl.bottomRightCorner<3, 3>() = a.transpose() * period_s;
  const Eigen::Matrix<double, 6, 6> e = vl.exp();
  k.phi = e.bottomRightCorner<3, 3>().transpose();
  Eigen::Matrix3d qd = k.phi * e.topRightCorner<3, 3>();
  qd = 0.5 * (qd + qd.transpose());
  // Input of a zero-order hold over one period (A is nilpotent: the series is exact).
  const Eigen::Matrix3d int_exp = Eigen::Matrix3d::Identity() * period_s +
                                  a * period_s * period_s / 2.0 +
                                  a * a * period_s * period_s * period_s / 6.0;
  k.gamma = int_exp * b;

  // Steady state of the Riccati recursion (predict, then update; Joseph form).
  const double r = measurement_std * measurement_std;
  const Eigen::RowVector3d h(1.0, 0.0, 0.0);
  Eigen::Matrix3d p = qd + Eigen::Matrix3d::Identity() * r;
  Eigen::Vector3d gain = Eigen::Vector3d::Zero();
  for (int it = 0; it < 2000000; ++it) {
    const Eigen::Matrix3d pm = k.phi * p * k.phi.transpose() + qd;
    const Eigen::Vector3d g = pm.col(0) / (pm(0, 0) + r);
    const Eigen::Matrix3d ikh = Eigen::Matrix3d::Identity() - g * h;
    Eigen::Matrix3d pn = ikh * pm * ikh.transpose() + g * r * g.transpose();
    pn = 0.5 * (pn + pn.transpose());
    const double change = (g - gain).norm();
    gain = g;
    p = pn;
    if (it > 10 && change <= 1e-15 * (1.0 + g.norm())) break;
  }
  k.gain = gain;
  k.covariance = p;
  k.process_covariance = qd;
  k.measurement_variance = r;
  const Eigen::Matrix3d err = (Eigen::Matrix3d::Identity() - gain * h) * k.phi;
  const Eigen::VectorXcd poles = linalg::eigenvalues(err);
  for (int i = 0; i < 3; ++i) {
    const std::complex<double> z = poles(i);
    k.error_poles_s[static_cast<std::size_t>(i)] = std::log(z) / period_s;
    k.error_pole_magnitudes[static_cast<std::size_t>(i)] = std::abs(z);
  }
  std::sort(k.error_pole_magnitudes.begin(), k.error_pole_magnitudes.end());
  std::sort(k.error_poles_s.begin(), k.error_poles_s.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              return std::abs(a) < std::abs(b);
            });
  return k;
}

Estimator::Estimator(const EstimatorConfig& config) : config_(config) {
  validate_estimator_config(config_);
  for (int i = 0; i < 8; ++i) {
    lpf_a_(i) = std::exp(-config_.lpf_cutoff(i) * config_.period_s);
    if (config_.kind == EstimatorKind::kKf) {
      kalman_[static_cast<std::size_t>(i)] = design_kalman_axis(
          config_.kf_inertia(i), config_.kf_accel_noise(i), config_.kf_disturbance_noise(i),
          config_.kf_measurement_std(i), config_.period_s);
    }
  }
}

void Estimator::reset(const model::Vec8& q0, const model::Vec8& tau0) {
  w_ = q0;
  q_prev_ = q0;
  x_.setZero();
  x_.row(0) = q0.transpose();
  // d absorbs what the known input does not explain: at rest q̈ = τ0/m + d = 0.
  x_.row(2) = (-tau0.cwiseQuotient(config_.kf_inertia)).transpose();
  estimate_.q = q0;
  estimate_.qd.setZero();
  initialized_ = true;
  transient_ = config_.kind == EstimatorKind::kKf;
  for (std::size_t i = 0; i < 8; ++i) {
    p_[i].setZero();
    p_[i](0, 0) = kalman_[i].measurement_variance;
  }
}

const StateEstimate& Estimator::update(const model::Vec8& q_measured,
                                       const model::Vec8& tau_applied_last) {
  const model::Vec8 y = q_measured - config_.measurement_bias;
  if (!initialized_) reset(y, tau_applied_last);
  if (config_.kind == EstimatorKind::kLpf) {
    // docs/control.md §2.1: w_k = a_v w_{k-1} + (1 - a_v) q_{k-1}, q̇̂_k = g_v (q_k - w_k): exact ZOH
    // of the filter state, so the estimate is the pseudo-derivative g_v s/(s + g_v) q.
    w_ = lpf_a_.cwiseProduct(w_) + (model::Vec8::Ones() - lpf_a_).cwiseProduct(q_prev_);
    estimate_.qd = config_.lpf_cutoff.cwiseProduct(y - w_);
    estimate_.q = y;
    q_prev_ = y;
    return estimate_;
  }
  bool converged = true;
  for (int i = 0; i < 8; ++i) {
    const KalmanAxis& k = kalman_[static_cast<std::size_t>(i)];
    const Eigen::Vector3d xm = k.phi * x_.col(i) + k.gamma * tau_applied_last(i);
    if (!transient_) {
      x_.col(i) = xm + k.gain * (y(i) - xm(0));
      continue;
    }
    // Time-varying gain from P0 = diag(R, 0, 0) (Joseph form), until it meets the steady state.
    Eigen::Matrix3d& p = p_[static_cast<std::size_t>(i)];
    const Eigen::Matrix3d pm = k.phi * p * k.phi.transpose() + k.process_covariance;
    const Eigen::Vector3d g = pm.col(0) / (pm(0, 0) + k.measurement_variance);
    Eigen::Matrix3d ikh = Eigen::Matrix3d::Identity();
    ikh.col(0) -= g;
    p = ikh * pm * ikh.transpose() + g * k.measurement_variance * g.transpose();
    x_.col(i) = xm + g * (y(i) - xm(0));
    converged = converged && (g - k.gain).norm() <= 1e-4 * k.gain.norm();
  }
  if (transient_ && converged) transient_ = false;
  estimate_.q = x_.row(0).transpose();
  estimate_.qd = x_.row(1).transpose();
  return estimate_;
}

model::Vec8 Estimator::disturbance() const {
  if (config_.kind == EstimatorKind::kLpf) return model::Vec8::Zero();
  return x_.row(2).transpose();
}

}  // namespace amsys::estimation
