#pragma once
// Actuator fault diagnosis for the operator (the supervisor), from what the controller already
// computes: the DOb disturbance estimate and the commands. Nothing of it goes back into the
// controller: the fault tolerance stays passive.
//
// Method (docs/architecture.md, "Diagnosis"): with nominal input matrix B and a loss delta_j on
// actuator j, the DOb sees tau_dis = (M - Mn) qdd + C qd + G + B diag(delta) u. The supervisor
// removes the expected gravity G(q_hat) (with the payload the plant reports), low-pass filters the
// residual and the commands, and fits the residual's z, theta and phi rows with the smallest set
// of faulty rotors (greedy: the confirmed ones plus the one rotor that explains most of the rest);
// each servo with its own row while it carries a torque. A fitted loss above the threshold held
// for confirm_s is reported; a reported one whose loss stays below clear_threshold for clear_s is
// withdrawn (repaired). Verdicts are held (filters still run) while the quasi-steady reading does
// not hold: after the start, after a payload change, and while (and shortly after) the vehicle is
// tilted far or not holding its altitude: there the DOb also sees (M - Mn) qdd.

#include <array>
#include <cstdint>

#include "amsys/model/params.hpp"
#include "amsys/model/types.hpp"

namespace amsys::runtime {

struct DiagnosisOptions {
  // Tuned on the in-process closed loop (tests/services/test_core_diagnosis.cpp): fault-free, the
  // largest fitted rotor loss stays below 0.06 and no servo candidate reaches the threshold.
  double filter_tau_s = 0.15;       // low-pass of the residual and of the commands (rotors)
  double joint_filter_tau_s = 0.3;  // the same for the servos (their rows are noisier)
  double loss_threshold = 0.10;     // a fitted loss above this is a candidate fault
  double confirm_s = 0.4;           // held this long before it is reported
  double max_fit_error = 0.35;      // remaining residual / residual for a good fit
  double min_joint_torque = 0.08;   // N*m: a servo's loss is observable only while it works
  double warmup_s = 1.0;            // no verdict before the filters have settled
  double settle_s = 1.0;            // nor this long after the payload changed, or after ...
  double max_tilt_rad = 0.25;       // ... |theta| or |phi| was beyond this, or ...
  double max_vertical_speed = 0.3;  // ... |dz/dt| (m/s, low-passed): the altitude is not held
  double clear_threshold = 0.05;    // a reported loss below this ...
  double clear_s = 1.0;             // ... this long: withdrawn (repaired)
};

struct DiagnosisResult {
  std::array<bool, 6> faulty{};
  std::array<double, 6> estimated_loss{};
  std::array<double, 6> detected_t{-1, -1, -1, -1, -1, -1};  // s, plant time; -1: never
  // Before any threshold, the loss each actuator not yet confirmed would be given now: for the
  // rotors only the one that best explains what the confirmed faults leave (and only with a good
  // fit), for the servos while they carry a torque; 0 otherwise. For the operator's display and
  // the margins of the tests.
  std::array<double, 6> candidate_loss{};
};

class FaultDiagnoser {
 public:
  FaultDiagnoser(const model::VehicleParams& nominal, const DiagnosisOptions& options = {});

  // One sample of the controller's view: plant time t, estimated q, DOb estimate (q order),
  // command u, and the payload the plant reports holding.
  void update(double t, const model::Vec8& q_hat, const model::Vec8& tau_dis_hat,
              const model::Vec6& u, bool payload_attached, double payload_kg);

  const DiagnosisResult& result() const { return result_; }

 private:
  // One actuator's fitted loss this step: counts towards a verdict, or towards withdrawing one.
  void judge(std::size_t j, double t, double delta);

  model::VehicleParams nominal_;
  model::VehicleParams with_payload_;
  DiagnosisOptions options_;
  bool started_ = false;
  double t0_ = 0.0;
  double last_t_ = 0.0;
  model::Vec8 residual_ = model::Vec8::Zero();
  model::Vec6 u_filtered_ = model::Vec6::Zero();
  Eigen::Vector2d joint_residual_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d joint_u_ = Eigen::Vector2d::Zero();
  double z_last_ = 0.0;
  double vz_filtered_ = 0.0;
  std::array<double, 6> candidate_since_{-1, -1, -1, -1, -1, -1};
  std::array<double, 6> clear_since_{-1, -1, -1, -1, -1, -1};
  bool last_payload_ = false;
  double last_payload_kg_ = 0.0;
  double hold_until_ = 0.0;
  DiagnosisResult result_;
};

}  // namespace amsys::runtime
