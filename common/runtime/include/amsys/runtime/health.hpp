#pragma once
// The supervisor's judgement of each service, from what DDS tells it (samples, deadline and
// liveliness events) and from staleness of the stamps it sees.

#include <array>
#include <cstdint>
#include <string>

#include "amsys/runtime/convert.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

struct HealthOptions {
  double stale_s = 0.1;            // periodic output silent this long (100 periods): lost
  double degraded_window_s = 1.0;  // deadline misses counted over this window
  int degraded_misses = 5;         // this many in the window: degraded
  // The topics' deadline [s]. Deadline events that the next sample's source timestamp shows
  // to be the supervisor's own delay (the writer wrote within the deadline) are taken back.
  double deadline_s = 3e-3;
};

struct ServiceHealth {
  msg::HealthState level = msg::HealthState::lost;
  std::uint32_t missed_deadlines = 0;
  std::uint32_t liveliness_lost = 0;
  std::string last_error = "not seen yet";
};

// Times are a monotonic clock in seconds. Thread-compatible: the caller serialises access.
class HealthTracker {
 public:
  explicit HealthTracker(const HealthOptions& options = {});
  // `periodic`: the service publishes at the control rate (plant, estimator, controller).
  void on_sample(msg::ServiceId s, double now_s);
  // The same, with the writer's clock at the write (SampleInfo::source_ns, in seconds): the
  // deadline events since the previous sample stand only if the writer's own gap between the
  // two samples exceeds the deadline.
  void on_sample(msg::ServiceId s, double now_s, double source_s);
  void on_deadline_missed(msg::ServiceId s, double now_s);
  void on_liveliness(msg::ServiceId s, int alive_writers, double now_s);
  void mark_ok(msg::ServiceId s, double now_s);  // the supervisor itself
  const ServiceHealth& evaluate(msg::ServiceId s, double now_s);
  // Deadline events taken back so far (the observer's delays, not the writer's).
  std::uint64_t withdrawn_misses(msg::ServiceId s) const {
    return entries_[static_cast<int>(s)].withdrawn;
  }

 private:
  struct Entry {
    bool seen = false;
    bool alive = false;
    double last_sample_s = -1e9;
    std::array<double, 64> miss_times{};
    std::size_t miss_next = 0;
    double last_source_s = -1.0;  // source timestamp of the last sample; < 0: none
    std::uint32_t pending = 0;    // deadline events since the last sample
    std::uint64_t withdrawn = 0;
    ServiceHealth health;
  };
  static bool periodic(msg::ServiceId s) {
    return s == msg::ServiceId::plant || s == msg::ServiceId::estimator ||
           s == msg::ServiceId::controller;
  }
  HealthOptions options_;
  std::array<Entry, kServiceCount> entries_{};
};

}  // namespace amsys::runtime
