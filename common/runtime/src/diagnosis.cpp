#include "amsys/runtime/diagnosis.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "amsys/model/dynamics.hpp"

namespace amsys::runtime {
namespace {
constexpr int kRows[3] = {model::kZ, model::kTheta, model::kPhi};
}

FaultDiagnoser::FaultDiagnoser(const model::VehicleParams& nominal, const DiagnosisOptions& options)
    : nominal_(nominal), with_payload_(nominal), options_(options) {}

void FaultDiagnoser::judge(std::size_t j, double t, double delta) {
  if (result_.faulty[j]) {
    result_.estimated_loss[j] = std::clamp(delta, 0.0, 1.0);
    if (delta < options_.clear_threshold) {
      if (clear_since_[j] < 0) clear_since_[j] = t;
      if (t - clear_since_[j] >= options_.clear_s) {
        result_.faulty[j] = false;
        result_.estimated_loss[j] = 0.0;
        result_.detected_t[j] = -1.0;
        clear_since_[j] = -1.0;
        candidate_since_[j] = -1.0;
      }
    } else {
      clear_since_[j] = -1.0;
    }
    return;
  }
  result_.candidate_loss[j] = delta;
  if (delta <= options_.loss_threshold) {
    candidate_since_[j] = -1.0;
    return;
  }
  if (candidate_since_[j] < 0) candidate_since_[j] = t;
  if (t - candidate_since_[j] >= options_.confirm_s) {
    result_.faulty[j] = true;
    result_.estimated_loss[j] = std::clamp(delta, 0.0, 1.0);
    result_.detected_t[j] = t;
    clear_since_[j] = -1.0;
  }
}

void FaultDiagnoser::update(double t, const model::Vec8& q_hat, const model::Vec8& tau_dis_hat,
                            const model::Vec6& u, bool payload_attached, double payload_kg) {
  // Expected static part of the disturbance: gravity of the nominal vehicle and held payload.
  const bool payload = payload_attached && payload_kg > 0.0;
  model::Vec8 g;
  if (payload) {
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
    joint_residual_ = r.tail<2>();
    joint_u_ = u.tail<2>();
    z_last_ = q_hat[model::kZ];
    hold_until_ = t + options_.warmup_s;
  } else {
    const double dt = t - last_t_;
    const double a = std::clamp(dt / options_.filter_tau_s, 0.0, 1.0);
    if (dt > 0.0) vz_filtered_ += a * ((q_hat[model::kZ] - z_last_) / dt - vz_filtered_);
    z_last_ = q_hat[model::kZ];
    residual_ += a * (r - residual_);
    u_filtered_ += a * (u - u_filtered_);
    const double aj = std::clamp(dt / options_.joint_filter_tau_s, 0.0, 1.0);
    joint_residual_ += aj * (r.tail<2>() - joint_residual_);
    joint_u_ += aj * (u.tail<2>() - joint_u_);
  }
  last_t_ = t;
  // The model's gravity switches at once when the payload changes, the DOb estimate and the
  // commands follow over the loop's transient: no verdict until both have settled.
  if (payload != last_payload_ || (payload && payload_kg != last_payload_kg_)) {
    hold_until_ = std::max(hold_until_, t + options_.settle_s);
  }
  last_payload_ = payload;
  last_payload_kg_ = payload ? payload_kg : 0.0;
  // Far from the quasi-steady flight the residual reading assumes (a vehicle the controller is
  // losing): no verdict, until the filters are clear of it again.
  if (std::abs(q_hat[model::kTheta]) > options_.max_tilt_rad ||
      std::abs(q_hat[model::kPhi]) > options_.max_tilt_rad ||
      std::abs(vz_filtered_) > options_.max_vertical_speed) {
    hold_until_ = std::max(hold_until_, t + options_.settle_s);
  }
  result_.candidate_loss.fill(0.0);
  if (t < hold_until_) {
    candidate_since_.fill(-1.0);
    clear_since_.fill(-1.0);
    return;
  }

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
  for (std::size_t j = 0; j < 4; ++j) in_set[j] = result_.faulty[j];
  int best = -1;
  double best_err = rv.norm();
  Eigen::Vector4d best_delta = Eigen::Vector4d::Zero();
  for (int c = -1; c < 4; ++c) {
    if (c >= 0 && in_set[static_cast<std::size_t>(c)]) continue;
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 4> a(3, 0);
    int idx[4];
    int n = 0;
    for (int j = 0; j < 4; ++j) {
      if (in_set[static_cast<std::size_t>(j)] || j == c) {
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
    const auto js = static_cast<std::size_t>(j);
    if (result_.faulty[js]) {
      judge(js, t, best_delta[j]);
    } else if (j == best && fit < options_.max_fit_error) {
      judge(js, t, best_delta[j]);
    } else {
      candidate_since_[js] = -1.0;
    }
  }
  // Servos: their own row, while they carry a torque.
  for (int j = 4; j < 6; ++j) {
    const auto js = static_cast<std::size_t>(j);
    const int row = model::kTheta1 + (j - 4);
    const double uj = joint_u_[j - 4];
    const double produced = b(row, j) * uj;
    if (std::abs(uj) < options_.min_joint_torque || std::abs(produced) < 1e-9) {
      // Not observable now: verdicts and estimates stand as they are.
      candidate_since_[js] = -1.0;
      clear_since_[js] = -1.0;
      continue;
    }
    judge(js, t, joint_residual_[j - 4] / produced);
  }
}

}  // namespace amsys::runtime
