#include "amsys/control/allocation.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace amsys::control {

AttitudeReference attitude_reference(double fx, double fy, double fz, double psi,
                                     AttitudeReferenceMode mode) {
  const double c = std::cos(psi), s = std::sin(psi);
  AttitudeReference r;
  if (mode == AttitudeReferenceMode::kSmallAngle) {
    // f_z is the DOb-compensated vertical force (≈ m g), never near zero in flight; guard the
    // division all the same so that a free-fall request cannot produce Inf.
    const double fz_safe = std::max(fz, 1e-3);
    r.theta = (c * fx + s * fy) / fz_safe;
    r.phi = (s * fx - c * fy) / fz_safe;
  } else {
    const double norm = std::sqrt(fx * fx + fy * fy + fz * fz);
    r.theta = std::atan2(c * fx + s * fy, fz);
    r.phi = norm > 1e-9 ? std::asin(std::clamp((s * fx - c * fy) / norm, -1.0, 1.0)) : 0.0;
  }
  return r;
}

Allocation make_allocation(const model::Mat86& b) {
  Allocation a;
  a.rotor_block = b.block<4, 4>(2, 0);
  a.rotor_inverse = a.rotor_block.inverse();
  a.servo_gain << b(6, 4), b(7, 5);
  return a;
}

model::Vec6 allocate(const Allocation& a, const model::Vec8& tau_request) {
  model::Vec6 u;
  u.head<4>() = a.rotor_inverse * tau_request.segment<4>(2);
  u(4) = tau_request(6) / a.servo_gain(0);
  u(5) = tau_request(7) / a.servo_gain(1);
  return u;
}

}  // namespace amsys::control
