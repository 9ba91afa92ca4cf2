#pragma once
// planning::TrajectorySegment <-> msg::TrajectorySegment, the one conversion the planner, the
// controller and the recorder share. Header-only: its users link amsys_planning and
// amsys_transport; the transport library itself stays free of the planning code.
//
// Times travel as integer nanoseconds and come back by division (amsys/util/time.hpp), so whole
// and decimal seconds of a scenario file come back bit for bit (60 s stays 60.0).

#include <cstdint>

#include "amsys/planning/trajectory.hpp"
#include "amsys/transport/messages.hpp"
#include "amsys/util/time.hpp"

namespace amsys::transport {

// The segment's own fields (times, boundary states); the plan fields (plan_id, segment_id,
// segment_count) and seq/stamp_ns are the caller's.
inline void fill_segment(msg::TrajectorySegment& out, const planning::TrajectorySegment& s) {
  out.t0_ns = util::nanoseconds(s.t0_s);
  out.duration_ns = util::nanoseconds(s.duration_s);
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.p0[k] = s.p0[i];
    out.v0[k] = s.v0[i];
    out.a0[k] = s.a0[i];
    out.pf[k] = s.pf[i];
    out.vf[k] = s.vf[i];
    out.af[k] = s.af[i];
  }
}

inline planning::TrajectorySegment segment_from_message(const msg::TrajectorySegment& m) {
  planning::TrajectorySegment s;
  s.t0_s = util::seconds(m.t0_ns);
  s.duration_s = util::seconds(m.duration_ns);
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    s.p0[i] = m.p0[k];
    s.v0[i] = m.v0[k];
    s.a0[i] = m.a0[k];
    s.pf[i] = m.pf[k];
    s.vf[i] = m.vf[k];
    s.af[i] = m.af[k];
  }
  return s;
}

}  // namespace amsys::transport
