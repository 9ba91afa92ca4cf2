#pragma once
// Times on the wire are integer nanoseconds; the services, tools and transport convert them to and
// from seconds only here, so that all of them and the model's own clock (model::PlantCore) do it
// the same way, bit for bit.
#include <cmath>
#include <cstdint>

namespace amsys::util {

// Seconds of a scenario or plan (a scheduled time, a duration) as they travel.
inline std::int64_t nanoseconds(double s) {
  return static_cast<std::int64_t>(std::llround(s * 1e9));
}

// And back: division keeps whole and decimal seconds exact (60 s stays 60.0), so plans and
// schedules equal the scenario file's values bit for bit.
inline double seconds(std::int64_t ns) {
  return static_cast<double>(ns) / 1e9;
}

// Plant time of a sample's stamp, exactly as the plant computes its own time
// (model::PlantSample::t = stamp_ns * 1e-9): the reference sampled at it equals amsys-sim's.
inline double plant_seconds(std::int64_t stamp_ns) {
  return static_cast<double>(stamp_ns) * 1e-9;
}

}  // namespace amsys::util
