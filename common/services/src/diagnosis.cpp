#include "amsys/services/diagnosis.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "amsys/model/dynamics.hpp"

namespace amsys::services {
namespace {
constexpr int kRows[3] = {model::kZ, model::kTheta, model::kPhi};
}

FaultDiagnoser::FaultDiagnoser(const model::VehicleParams& nominal, const DiagnosisOptions& options)
    : nominal_(nominal), with_payload_(nominal), options_(options) {}

void FaultDiagnoser::update(double t, const model::Vec8& q_hat, const model::Vec8& tau_dis_hat,
                            const model::Vec6& u, bool payload_attached, double payload_kg) {
  // Expected static part of the disturbance: gravity of the nominal vehicle and held payload.
  model::Vec8 g;
  if (payload_attached && payload_kg > 0.0) {
    with_payload_.payload_mass = payload_kg;
    g = model::gravity_vector(with_payload_, q_hat, true);
  } else {
    g = model::gravity_vector(nominal_, q_hat, false);
  }
  const model::Vec8 r = tau_dis_hat - g;
  if (!started_) {
    started_ = true;
    t0_ = t;
    residual_ = r;
    u_filtered_ = u;
  } else {
    const double a = std::clamp((t - last_t_) / options_.filter_tau_s, 0.0, 1.0);
    residual_ += a * (r - residual_);
    u_filtered_ += a * (u - u_filtered_);
  }
  last_t_ = t;
  if (t - t0_ < options_.warmup_s) return;

  const model::Mat86 b = model::input_matrix(nominal_, q_hat);
  // Row scaling: moments divided by the arm length so all three rows are forces.
  const double w[3] = {1.0, 1.0 / nominal_.d, 1.0 / nominal_.d};
  Eigen::Vector3d rv;
  Eigen::Matrix<double, 3, 4> cols;
  for (int i = 0; i < 3; ++i) {
    rv[i] = w[i] * residual_[kRows[i]];
    for (int j = 0; j < 4; ++j) cols(i, j) = w[i] * b(kRows[i], j) * u_filtered_[j];
  }
  // Fit the residual with the rotors already judged faulty plus, in turn, each other rotor;
  // keep the candidate that explains most of it.
  std::array<bool, 4> in_set{};
  for (int j = 0; j < 4; ++j) in_set[j] = result_.faulty[j];
  int best = -1;
  double best_err = rv.norm();
  Eigen::Vector4d best_delta = Eigen::Vector4d::Zero();
  for (int c = -1; c < 4; ++c) {
    if (c >= 0 && in_set[c]) continue;
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 4> a(3, 0);
    int idx[4];
    int n = 0;
    for (int j = 0; j < 4; ++j) {
      if (in_set[j] || j == c) {
        a.conservativeResize(3, n + 1);
        a.col(n) = cols.col(j);
        idx[n++] = j;
      }
    }
    if (n == 0 || n > 3) continue;
    const Eigen::VectorXd x = a.colPivHouseholderQr().solve(rv);
    const double err = (a * x - rv).norm();
    if (c == -1 || err < best_err) {
      if (c >= 0) best = c;
      best_err = err;
      best_delta.setZero();
      for (int k = 0; k < n; ++k) best_delta[idx[k]] = x[k];
    }
  }
  const double fit = rv.norm() > 1e-9 ? best_err / rv.norm() : 0.0;
  for (int j = 0; j < 4; ++j) {
    if (result_.faulty[j]) result_.estimated_loss[j] = std::clamp(best_delta[j], 0.0, 1.0);
  }
  for (int j = 0; j < 4; ++j) {
    const bool candidate =
        (j == best) && best_delta[j] > options_.loss_threshold && fit < options_.max_fit_error;
    if (!candidate) {
      if (!result_.faulty[j]) candidate_since_[j] = -1;
      continue;
    }
    if (candidate_since_[j] < 0) candidate_since_[j] = t;
    if (t - candidate_since_[j] >= options_.confirm_s) {
      result_.faulty[j] = true;
      result_.estimated_loss[j] = std::clamp(best_delta[j], 0.0, 1.0);
      result_.detected_t[j] = t;
    }
  }
  // Servos: their own row, while they carry a torque.
  for (int j = 4; j < 6; ++j) {
    const int row = model::kTheta1 + (j - 4);
    const double produced = b(row, j) * u_filtered_[j];
    if (std::abs(u_filtered_[j]) < options_.min_joint_torque || std::abs(produced) < 1e-9) {
      if (!result_.faulty[j]) candidate_since_[j] = -1;
      continue;
    }
    const double delta = residual_[row] / produced;
    if (result_.faulty[j]) {
      result_.estimated_loss[j] = std::clamp(delta, 0.0, 1.0);
      continue;
    }
    if (delta > options_.loss_threshold) {
      if (candidate_since_[j] < 0) candidate_since_[j] = t;
      if (t - candidate_since_[j] >= options_.confirm_s) {
        result_.faulty[j] = true;
        result_.estimated_loss[j] = std::clamp(delta, 0.0, 1.0);
        result_.detected_t[j] = t;
      }
    } else {
      candidate_since_[j] = -1;
    }
  }
}

}  // namespace amsys::services
