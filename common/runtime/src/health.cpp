#include "amsys/runtime/health.hpp"

#include <algorithm>

namespace amsys::runtime {

HealthTracker::HealthTracker(const HealthOptions& options) : options_(options) {}

void HealthTracker::on_sample(msg::ServiceId s, double now_s) {
  Entry& e = entries_[static_cast<int>(s)];
  e.seen = true;
  e.alive = true;
  e.last_sample_s = now_s;
}

void HealthTracker::on_sample(msg::ServiceId s, double now_s, double source_s) {
  Entry& e = entries_[static_cast<int>(s)];
  if (e.pending > 0 && e.last_source_s >= 0.0 &&
      source_s - e.last_source_s <= options_.deadline_s) {
    // The writer kept its deadline: the events came from this process's own delay in taking
    // the samples. Take them back, from the count and from the degraded window.
    const std::uint32_t n = std::min<std::uint32_t>(e.pending, e.health.missed_deadlines);
    e.health.missed_deadlines -= n;
    e.withdrawn += n;
    for (std::uint32_t i = 0; i < std::min<std::size_t>(n, e.miss_times.size()); ++i) {
      e.miss_times[--e.miss_next % e.miss_times.size()] = 0.0;
    }
  }
  e.pending = 0;
  e.last_source_s = source_s;
  on_sample(s, now_s);
}

void HealthTracker::on_deadline_missed(msg::ServiceId s, double now_s) {
  Entry& e = entries_[static_cast<int>(s)];
  if (!e.seen) return;  // silence before the first sample is "not seen yet", not a miss
  ++e.health.missed_deadlines;
  ++e.pending;
  e.miss_times[e.miss_next++ % e.miss_times.size()] = now_s;
}

void HealthTracker::on_liveliness(msg::ServiceId s, int alive_writers, double now_s) {
  Entry& e = entries_[static_cast<int>(s)];
  if (alive_writers > 0) {
    e.seen = true;
    e.alive = true;
    if (!periodic(s)) e.last_sample_s = now_s;
  } else if (e.alive) {
    e.alive = false;
    ++e.health.liveliness_lost;
  }
}

void HealthTracker::mark_ok(msg::ServiceId s, double now_s) {
  on_sample(s, now_s);
}

const ServiceHealth& HealthTracker::evaluate(msg::ServiceId s, double now_s) {
  Entry& e = entries_[static_cast<int>(s)];
  ServiceHealth& h = e.health;
  if (!e.seen) {
    h.level = msg::HealthState::lost;
    h.last_error = "not seen yet";
    return h;
  }
  if (!e.alive) {
    h.level = msg::HealthState::lost;
    h.last_error = "liveliness lost";
    return h;
  }
  if (periodic(s) && now_s - e.last_sample_s > options_.stale_s) {
    h.level = msg::HealthState::lost;
    h.last_error = "no sample for " + std::to_string(now_s - e.last_sample_s).substr(0, 4) + " s";
    return h;
  }
  int recent = 0;
  for (double t : e.miss_times) recent += (t > 0.0 && now_s - t <= options_.degraded_window_s);
  if (recent >= options_.degraded_misses) {
    h.level = msg::HealthState::degraded;
    h.last_error = std::to_string(recent) + " missed deadlines in the last second";
    return h;
  }
  h.level = msg::HealthState::ok;
  return h;
}

}  // namespace amsys::runtime
