#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "amsys/planning/trajectory.hpp"

namespace amsys::sim {

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;

// Everything known about one control step k at plant time t_k = k / rate: the truth the
// measurement was taken from, what the estimator and controller made of it, and the command they
// answered with. One record feeds the CSV groups (signals.hpp) and the metrics (metrics.hpp), in
// amsys-sim and in a recorder that assembles it from topics.
struct StepRecord {
  std::uint64_t seq = 0;
  double t_s = 0.0;

  // truth.csv
  Vec8 q = Vec8::Zero();
  Vec8 qd = Vec8::Zero();
  Vec3 ee_position = Vec3::Zero();
  Mat3 ee_rotation = Mat3::Identity();
  double payload_kg = 0.0;

  // measurement.csv
  Vec8 q_measured = Vec8::Zero();

  // estimate.csv
  Vec8 q_hat = Vec8::Zero();
  Vec8 qd_hat = Vec8::Zero();

  // reference.csv: ζ_r and its derivatives, eq. (16)'s attitude reference, the reference
  // end-effector pose FK([ζ_r, θ = 0, φ = 0]) and the end-effector error against the truth.
  planning::ZetaReference reference;
  double theta_ref = 0.0;
  double phi_ref = 0.0;
  Vec3 ee_ref_position = Vec3::Zero();
  Mat3 ee_ref_rotation = Mat3::Identity();
  double ee_position_error_m = 0.0;
  double ee_orientation_error_rad = 0.0;

  // command.csv
  Vec6 u = Vec6::Zero();            // sent to the plant (after the controller's last guard)
  Vec6 u_unclipped = Vec6::Zero();  // mixer output before the last guard
  bool guard_clipped = false;

  // dob.csv (q order)
  Vec8 tau_dis_hat = Vec8::Zero();
  Vec8 qdd_des = Vec8::Zero();
  Vec8 tau_des = Vec8::Zero();

  // faults.csv: efficiency the plant applies per actuator (1 = healthy), drag-ratio gain per rotor
  Vec6 actuator_efficiency = Vec6::Ones();
  Vec4 drag_ratio_gain = Vec4::Ones();

  // constraints.csv
  int active_constraints = 0;
  int qp_iterations = 0;
  bool plant_clipped = false;  // the plant clipped this command to its physical limits
  std::uint64_t guard_clip_count = 0;
  std::uint64_t plant_clip_count = 0;
};

}  // namespace amsys::sim
