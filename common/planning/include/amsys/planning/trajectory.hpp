#pragma once

#include <array>
#include <vector>

#include "amsys/planning/kinematics.hpp"
#include "amsys/planning/quintic.hpp"

namespace amsys::planning {

// ζ_r, ζ̇_r, ζ̈_r at one instant: what the controller takes as reference (docs/control.md §2.3).
struct ZetaReference {
  Vec6 position = Vec6::Zero();
  Vec6 velocity = Vec6::Zero();
  Vec6 acceleration = Vec6::Zero();
};

// One timed segment for all six ζ axes: the unit that travels as a trajectory-segment message.
// Each axis is the quintic fixed by its start {p0, v0, a0} and end {pf, vf, af} over [t0, t0 + T]
// in plant time. These 2 + 36 numbers are the whole description.
struct TrajectorySegment {
  double t0_s = 0.0;
  double duration_s = 0.0;
  Vec6 p0 = Vec6::Zero(), v0 = Vec6::Zero(), a0 = Vec6::Zero();
  Vec6 pf = Vec6::Zero(), vf = Vec6::Zero(), af = Vec6::Zero();

  // Holding ζ from t0 on.
  static TrajectorySegment hold(double t0_s, const Vec6& zeta);
  // Rest-to-rest quintic from `from` to `to` (docs/control.md §2.7).
  static TrajectorySegment rest_to_rest(double t0_s, double duration_s, const Vec6& from,
                                        const Vec6& to);
  // From an arbitrary state (e.g. the middle of a running segment) to rest at `to`.
  static TrajectorySegment from_state(double t0_s, double duration_s, const ZetaReference& from,
                                      const Vec6& to);
  double t_end_s() const { return t0_s + duration_s; }
};

// A piecewise-quintic ζ reference: a list of segments ordered by start time. Segment k is in force
// on [t0_k, t0_{k+1}); a segment that has ended holds its end state until the next one starts.
// Adding a segment drops every segment starting at or after it (a new goal supersedes the plan),
// so the list is always ordered and a receiver that applies the same segments in the same order
// samples bit-identical references.
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(const TrajectorySegment& first) { add(first); }

  // Throws std::invalid_argument on a non-finite value or negative duration.
  void add(const TrajectorySegment& segment);
  void clear() {
    segments_.clear();
    axes_.clear();
  }

  // Before the first segment: its start state. Empty trajectory: throws std::logic_error.
  ZetaReference sample(double t_s) const;

  const std::vector<TrajectorySegment>& segments() const { return segments_; }
  bool empty() const { return segments_.empty(); }

 private:
  std::vector<TrajectorySegment> segments_;
  std::vector<std::array<QuinticSegment, 6>> axes_;
};

}  // namespace amsys::planning
