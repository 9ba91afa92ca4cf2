#include "amsys/planning/quintic.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace amsys::planning {

QuinticSegment::QuinticSegment(double t0_s, double duration_s, AxisState start, AxisState end)
    : t0_(t0_s), duration_(duration_s), start_(start), end_(end) {
  if (!std::isfinite(t0_s) || !std::isfinite(duration_s) || duration_s < 0.0) {
    throw std::invalid_argument(
        "quintic segment needs a finite start and a duration >= 0, got t0 " + std::to_string(t0_s) +
        ", T " + std::to_string(duration_s));
  }
  if (duration_ == 0.0) return;
  const double t = duration_;
  // Start conditions fix b0..b2; the end conditions give a 3×3 system in b3..b5 whose solution
  // in normalised time is below (residuals of position, velocity·T and acceleration·T²).
  b_[0] = start.p;
  b_[1] = start.v * t;
  b_[2] = 0.5 * start.a * t * t;
  const double dp = end.p - (b_[0] + b_[1] + b_[2]);
  const double dv = (end.v - start.v - start.a * t) * t;
  const double da = (end.a - start.a) * t * t;
  b_[3] = 10.0 * dp - 4.0 * dv + 0.5 * da;
  b_[4] = -15.0 * dp + 7.0 * dv - da;
  b_[5] = 6.0 * dp - 3.0 * dv + 0.5 * da;
}

QuinticSegment QuinticSegment::rest_to_rest(double t0_s, double duration_s, double q0, double qf) {
  return QuinticSegment(t0_s, duration_s, AxisState{q0, 0.0, 0.0}, AxisState{qf, 0.0, 0.0});
}

AxisState QuinticSegment::sample(double t_s) const {
  if (t_s < t0_) return start_;
  if (t_s >= t0_ + duration_) return end_;  // also every t >= t0 when T = 0
  if (t_s == t0_) return start_;
  const double s = (t_s - t0_) / duration_;
  const double inv_t = 1.0 / duration_;
  AxisState out;
  out.p = b_[0] + s * (b_[1] + s * (b_[2] + s * (b_[3] + s * (b_[4] + s * b_[5]))));
  out.v =
      (b_[1] + s * (2.0 * b_[2] + s * (3.0 * b_[3] + s * (4.0 * b_[4] + s * 5.0 * b_[5])))) * inv_t;
  out.a = (2.0 * b_[2] + s * (6.0 * b_[3] + s * (12.0 * b_[4] + s * 20.0 * b_[5]))) * inv_t * inv_t;
  return out;
}

}  // namespace amsys::planning
