#pragma once

namespace amsys::planning {

// Position, velocity and acceleration of one axis at one instant.
struct AxisState {
  double p = 0.0;
  double v = 0.0;
  double a = 0.0;
};

// One quintic polynomial q(t) = Σ c_k (t − t0)^k, k = 0…5, on [t0, t0 + T], fixed by its boundary
// values (docs/control.md §2.7). The eight numbers {t0, T, start, end} are the whole description:
// whoever holds them (amsys-sim, the planner service, a controller across DDS) samples the same
// values, because the coefficients are always computed from them by this one class. Outside [t0, t0
// + T] the segment holds its boundary state: before t0 the start, after the end the end (exactly,
// so a rest-to-rest segment ends on its target bit for bit). T = 0 is a step to the end.
class QuinticSegment {
 public:
  QuinticSegment() = default;
  QuinticSegment(double t0_s, double duration_s, AxisState start, AxisState end);
  // Rest-to-rest: q0 → qf with zero velocity and acceleration at both ends (docs/control.md §2.7).
  static QuinticSegment rest_to_rest(double t0_s, double duration_s, double q0, double qf);

  AxisState sample(double t_s) const;

  double t0() const { return t0_; }
  double duration() const { return duration_; }
  double t_end() const { return t0_ + duration_; }
  const AxisState& start() const { return start_; }
  const AxisState& end() const { return end_; }

 private:
  double t0_ = 0.0;
  double duration_ = 0.0;
  AxisState start_;
  AxisState end_;
  // Coefficients in normalised time s = (t − t0)/T: q = Σ b_k s^k (b_k = c_k T^k); better
  // conditioned than powers of t and exact for the rest-to-rest form (b = Δ·[0,0,0,10,−15,6]).
  double b_[6] = {0, 0, 0, 0, 0, 0};
};

}  // namespace amsys::planning
