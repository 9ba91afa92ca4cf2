#include "amsys/control/allocation.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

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

HeadingChoice choose_yaw_torque(const Allocation& a, const Eigen::Vector4d& w,
                                const Eigen::Vector4d& f_min, const Eigen::Vector4d& f_max,
                                double cap) {
  cap = std::clamp(cap, 0.0, 1.0);
  // F(τ') = F0 + τ' g, affine in the yaw torque.
  Eigen::Vector4d w0 = w;
  w0(1) = 0.0;
  const Eigen::Vector4d f0 = a.rotor_inverse * w0;
  const Eigen::Vector4d g = a.rotor_inverse.col(1);
  constexpr double kMargin = 1e-9;  // N inside the limits: rounding must not reach the last guard
  constexpr double kTiny = 1e-12;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo = -kInf, hi = kInf;       // feasible τ'
  double first = kInf, last = -kInf;  // span of every rotor's own feasible τ'
  for (int j = 0; j < 4; ++j) {
    if (std::abs(g(j)) <= kTiny) continue;
    const double t1 = (f_min(j) + kMargin - f0(j)) / g(j);
    const double t2 = (f_max(j) - kMargin - f0(j)) / g(j);
    lo = std::max(lo, std::min(t1, t2));
    hi = std::min(hi, std::max(t1, t2));
    first = std::min(first, std::min(t1, t2));
    last = std::max(last, std::max(t1, t2));
  }
  HeadingChoice out;
  const double target = cap * w(1);
  if (!(first <= last)) {
    out.yaw_torque = target;  // the yaw torque moves no rotor
  } else if (lo <= hi) {
    out.yaw_torque = std::clamp(target, lo, hi);
  } else {
    // No τ' fits: the one of least excess. The excess is convex (a max of affine functions).
    const auto excess = [&](double t) {
      double e = 0.0;
      for (int j = 0; j < 4; ++j) {
        if (std::abs(g(j)) <= kTiny) continue;
        const double f = f0(j) + t * g(j);
        e = std::max({e, f_min(j) - f, f - f_max(j)});
      }
      return e;
    };
    double l = first, h = last;
    for (int it = 0; it < 80; ++it) {
      const double m1 = l + (h - l) / 3.0, m2 = h - (h - l) / 3.0;
      if (excess(m1) <= excess(m2)) {
        h = m2;
      } else {
        l = m1;
      }
    }
    out.yaw_torque = 0.5 * (l + h);
  }
  if (out.yaw_torque == w(1)) {
    out.authority = 1.0;
  } else {
    const double scale = std::max(std::abs(w(1)), std::abs(out.yaw_torque));
    out.authority = std::clamp(1.0 - std::abs(out.yaw_torque - w(1)) / scale, 0.0, 1.0);
  }
  return out;
}

model::Vec6 allocate_with_yaw_torque(const Allocation& a, const model::Vec8& tau_request,
                                     double yaw_torque) {
  if (yaw_torque == tau_request(3)) return allocate(a, tau_request);
  model::Vec8 tau = tau_request;
  tau(3) = yaw_torque;  // q order: x y z ψ θ φ θ1 θ2
  return allocate(a, tau);
}

}  // namespace amsys::control
