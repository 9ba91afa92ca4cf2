#pragma once
// Shared pieces of the DDS-free service-core tests: the tuned controller profile and the vehicle
// from deploy/config, and the hover reference at the scenarios' start (z = 1 m, arm hanging).

#include <string>

#include "amsys/control/controller.hpp"
#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/model/types.hpp"

namespace amsys::test {

inline const std::string kRoot = AMSYS_SOURCE_DIR;

inline control::ControllerProfile tuned_profile() {
  return control::load_controller_profile(kRoot + "/deploy/config/controller.yaml", "tuned");
}

// zeta = [x y z psi theta1 theta2] of the scenarios' start: hover at z = 1 m, arm hanging.
inline model::Vec6 hover_zeta() {
  return (model::Vec6() << 0, 0, 1, 0, 0, 0).finished();
}

// The controller's input at a hover reference for measurement `seq` taken at plant time t.
inline control::ControllerInput hover_input(double t, std::uint64_t seq, const model::Vec8& q_meas,
                                            const model::Vec6& zeta_ref = hover_zeta()) {
  control::ControllerInput in;
  in.t = t;
  in.measurement_seq = seq;
  in.q_measured = q_meas;
  in.zeta_ref = zeta_ref;
  return in;
}

}  // namespace amsys::test
