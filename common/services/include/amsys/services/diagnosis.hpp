#pragma once
// Actuator fault diagnosis for the operator (the supervisor), from what the controller already
// computes: the DOb disturbance estimate and the commands. Nothing of it goes back into the
// controller: the fault tolerance stays passive.
//
// Method (docs/architecture.md, "Diagnosis"): with nominal input matrix B and a loss delta_j on
// actuator j, the DOb sees tau_dis = (M - Mn) qdd + C qd + G + B diag(delta) u. The supervisor
// removes the expected gravity G(q_hat) (with the payload the plant reports), low-pass filters the
// residual, and fits it with the smallest set of faulty rotors (z, theta, phi rows) and, per
// joint, with the servo's own row.

#include <array>
#include <cstdint>

#include "amsys/model/params.hpp"
#include "amsys/model/types.hpp"

namespace amsys::services {

struct DiagnosisOptions {
  double filter_tau_s = 0.25;      // low-pass of the residual and of the commands
  double loss_threshold = 0.10;    // a fitted loss above this is a candidate fault
  double confirm_s = 0.3;          // held this long before it is reported
  double max_fit_error = 0.35;     // remaining residual / residual for a good fit
  double min_joint_torque = 0.05;  // N*m: a servo's loss is observable only while it works
  double warmup_s = 1.0;           // no verdict before the filters have settled
};

struct DiagnosisResult {
  std::array<bool, 6> faulty{};
  std::array<double, 6> estimated_loss{};
  std::array<double, 6> detected_t{-1, -1, -1, -1, -1, -1};  // s, plant time; -1: never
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
  model::VehicleParams nominal_;
  model::VehicleParams with_payload_;
  DiagnosisOptions options_;
  bool started_ = false;
  double t0_ = 0.0;
  double last_t_ = 0.0;
  model::Vec8 residual_ = model::Vec8::Zero();
  model::Vec6 u_filtered_ = model::Vec6::Zero();
  std::array<double, 6> candidate_since_{-1, -1, -1, -1, -1, -1};
  DiagnosisResult result_;
};

}  // namespace amsys::services
