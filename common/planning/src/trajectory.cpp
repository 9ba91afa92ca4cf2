#include "amsys/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amsys::planning {

TrajectorySegment TrajectorySegment::hold(double t0_s, const Vec6& zeta) {
  TrajectorySegment s;
  s.t0_s = t0_s;
  s.duration_s = 0.0;
  s.p0 = zeta;
  s.pf = zeta;
  return s;
}

TrajectorySegment TrajectorySegment::rest_to_rest(double t0_s, double duration_s, const Vec6& from,
                                                  const Vec6& to) {
  TrajectorySegment s;
  s.t0_s = t0_s;
  s.duration_s = duration_s;
  s.p0 = from;
  s.pf = to;
  return s;
}

TrajectorySegment TrajectorySegment::from_state(double t0_s, double duration_s,
                                                const ZetaReference& from, const Vec6& to) {
  TrajectorySegment s = rest_to_rest(t0_s, duration_s, from.position, to);
  s.v0 = from.velocity;
  s.a0 = from.acceleration;
  return s;
}

void Trajectory::add(const TrajectorySegment& seg) {
  const bool finite = std::isfinite(seg.t0_s) && std::isfinite(seg.duration_s) &&
                      seg.p0.allFinite() && seg.v0.allFinite() && seg.a0.allFinite() &&
                      seg.pf.allFinite() && seg.vf.allFinite() && seg.af.allFinite();
  if (!finite || seg.duration_s < 0.0) {
    throw std::invalid_argument("trajectory segment with a non-finite value or negative duration");
  }
  std::array<QuinticSegment, 6> axes;
  for (int i = 0; i < 6; ++i) {
    axes[i] = QuinticSegment(seg.t0_s, seg.duration_s, AxisState{seg.p0[i], seg.v0[i], seg.a0[i]},
                             AxisState{seg.pf[i], seg.vf[i], seg.af[i]});
  }
  auto it = std::lower_bound(segments_.begin(), segments_.end(), seg.t0_s,
                             [](const TrajectorySegment& s, double t) { return s.t0_s < t; });
  const auto keep = it - segments_.begin();
  segments_.resize(keep);
  axes_.resize(keep);
  segments_.push_back(seg);
  axes_.push_back(axes);
}

ZetaReference Trajectory::sample(double t_s) const {
  if (segments_.empty()) throw std::logic_error("sampling an empty trajectory");
  // The last segment that has started; before the first one, the first one (its start state).
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t_s,
                             [](double t, const TrajectorySegment& s) { return t < s.t0_s; });
  const std::size_t k = it == segments_.begin() ? 0 : (it - segments_.begin()) - 1;
  ZetaReference out;
  for (int i = 0; i < 6; ++i) {
    const AxisState a = axes_[k][i].sample(t_s);
    out.position[i] = a.p;
    out.velocity[i] = a.v;
    out.acceleration[i] = a.a;
  }
  return out;
}

}  // namespace amsys::planning
