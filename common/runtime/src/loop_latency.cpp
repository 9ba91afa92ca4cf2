#include "amsys/runtime/loop_latency.hpp"

#include <spdlog/fmt/fmt.h>
#include <algorithm>
#include <bit>
#include <cmath>

namespace amsys::runtime {

std::size_t LatencyHistogram::bin_of(std::uint64_t ns) {
  if (ns < 128) return static_cast<std::size_t>(ns);
  const auto e = static_cast<unsigned>(std::bit_width(ns)) - 7;  // ns >> e is in [64, 127]
  return 128 + (e - 1) * 64 + static_cast<std::size_t>((ns >> e) - 64);
}

std::uint64_t LatencyHistogram::bin_lower(std::size_t bin) {
  if (bin < 128) return bin;
  const std::size_t k = bin - 128;
  return (static_cast<std::uint64_t>(k % 64) + 64) << (k / 64 + 1);
}

std::uint64_t LatencyHistogram::bin_width(std::size_t bin) {
  return bin < 128 ? 1 : std::uint64_t{1} << ((bin - 128) / 64 + 1);
}

void LatencyHistogram::add(std::int64_t ns) {
  if (ns < 0) {
    ++negative_;
    return;
  }
  ++bins_[bin_of(static_cast<std::uint64_t>(ns))];
  min_ns_ = count_ == 0 ? ns : std::min(min_ns_, ns);
  max_ns_ = count_ == 0 ? ns : std::max(max_ns_, ns);
  ++count_;
}

double LatencyHistogram::percentile_ns(double p) const {
  if (count_ == 0) return 0.0;
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBins; ++b) {
    seen += bins_[b];
    if (seen >= rank) {
      const double mid = static_cast<double>(bin_lower(b)) +
                         (b < 128 ? 0.0 : 0.5 * static_cast<double>(bin_width(b)));
      return std::clamp(mid, static_cast<double>(min_ns_), static_cast<double>(max_ns_));
    }
  }
  return static_cast<double>(max_ns_);
}

namespace {

double round_us(double ns) {
  return std::round(ns / 100.0) / 10.0;  // 0.1 us
}

}  // namespace

nlohmann::json LatencyHistogram::summary_json() const {
  nlohmann::json j;
  j["count"] = count_;
  if (count_ == 0) {
    for (const char* k : {"min_us", "p50_us", "p90_us", "p99_us", "p999_us", "max_us"}) {
      j[k] = nullptr;
    }
  } else {
    j["min_us"] = round_us(static_cast<double>(min_ns_));
    j["p50_us"] = round_us(percentile_ns(0.5));
    j["p90_us"] = round_us(percentile_ns(0.9));
    j["p99_us"] = round_us(percentile_ns(0.99));
    j["p999_us"] = round_us(percentile_ns(0.999));
    j["max_us"] = round_us(static_cast<double>(max_ns_));
  }
  if (negative_ > 0) j["negative"] = negative_;
  return j;
}

nlohmann::json LatencyHistogram::bins_json() const {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t b = 0; b < kBins; ++b) {
    if (bins_[b] == 0) continue;
    const double lo = static_cast<double>(bin_lower(b)) * 1e-3;
    a.push_back({lo, lo + static_cast<double>(bin_width(b)) * 1e-3, bins_[b]});
  }
  return a;
}

const char* LoopLatency::series_name(Series s) {
  switch (s) {
    case loop:
      return "loop";
    case plant_to_estimator:
      return "plant_to_estimator";
    case estimator:
      return "estimator";
    case estimator_to_controller:
      return "estimator_to_controller";
    case controller:
      return "controller";
    case controller_to_plant:
      return "controller_to_plant";
    case kSeriesCount:
      break;
  }
  return "?";
}

void LoopLatency::on_command(const msg::ActuatorCommand& c, std::int64_t receive_ns, bool late) {
  // The periods since the last command had none fresh; this one has, unless it is late.
  periods_ += pending_periods_;
  without_fresh_ += pending_periods_;
  pending_periods_ = 0;
  if (late) {
    ++late_;
  } else if (!period_answered_) {
    ++periods_;
    period_answered_ = true;
  }
  // A difference of two stamps, when both were made.
  const auto add = [&](Series s, std::int64_t from, std::int64_t to) {
    if (from != 0 && to != 0) series_[s].add(to - from);
  };
  add(loop, c.measurement_send_ns, receive_ns);
  add(plant_to_estimator, c.measurement_send_ns, c.measurement_receive_ns);
  add(estimator, c.measurement_receive_ns, c.estimate_send_ns);
  add(estimator_to_controller, c.estimate_send_ns, c.estimate_receive_ns);
  add(controller, c.estimate_receive_ns, c.send_ns);
  add(controller_to_plant, c.send_ns, receive_ns);

  // Measurements between this command's and the last one's that no command answered: each was
  // not estimated, or its estimate not answered, or its command not received (the estimator's
  // and the controller's counters have gaps there in the last two cases).
  if (have_last_ && c.measurement_seq > last_measurement_seq_ && c.seq > last_command_seq_ &&
      c.estimate_seq > last_estimate_seq_) {
    const std::uint64_t measurements = c.measurement_seq - last_measurement_seq_ - 1;
    const std::uint64_t estimates = std::min(measurements, c.estimate_seq - last_estimate_seq_ - 1);
    const std::uint64_t commands =
        std::min(measurements - estimates, c.seq - last_command_seq_ - 1);
    skipped_controller_ += estimates;
    lost_to_plant_ += commands;
    skipped_estimator_ += measurements - estimates - commands;
  }
  if (!have_last_ || c.measurement_seq > last_measurement_seq_) {
    // A restarted estimator or controller counts from 0 again: start over from its command.
    have_last_ = true;
    last_measurement_seq_ = c.measurement_seq;
    last_estimate_seq_ = c.estimate_seq;
    last_command_seq_ = c.seq;
  }
}

void LoopLatency::end_period() {
  if (period_answered_) {
    period_answered_ = false;  // counted when its command came
  } else if (have_last_) {
    ++pending_periods_;
  }
}

nlohmann::json LoopLatency::to_json() const {
  nlohmann::json j;
  nlohmann::json hist;
  for (std::size_t s = 0; s < kSeriesCount; ++s) {
    const char* name = series_name(static_cast<Series>(s));
    j[name] = series_[s].summary_json();
    hist[name] = series_[s].bins_json();
  }
  j["periods"] = periods_;
  j["periods_without_fresh_command"] = without_fresh_;
  j["late_commands"] = late_;
  j["without_fresh_command_by"] = {{"estimator", skipped_estimator_},
                                   {"controller", skipped_controller_},
                                   {"controller_to_plant", lost_to_plant_},
                                   {"late", late_}};
  j["histograms"] = hist;
  return j;
}

namespace {

std::string cell(const nlohmann::json& row, const char* key) {
  return row.contains(key) && row[key].is_number() ? fmt::format("{:.1f}", row[key].get<double>())
                                                   : std::string("-");
}

std::uint64_t count_of(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<std::uint64_t>() : 0;
}

}  // namespace

std::string latency_table(const nlohmann::json& latency) {
  std::string out =
      fmt::format("{:<24} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "series", "count", "min_us",
                  "p50_us", "p90_us", "p99_us", "p999_us", "max_us");
  for (std::size_t s = 0; s < LoopLatency::kSeriesCount; ++s) {
    const char* name = LoopLatency::series_name(static_cast<LoopLatency::Series>(s));
    if (!latency.contains(name)) continue;
    const nlohmann::json& r = latency[name];
    out += fmt::format("{:<24} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}", name,
                       count_of(r, "count"), cell(r, "min_us"), cell(r, "p50_us"),
                       cell(r, "p90_us"), cell(r, "p99_us"), cell(r, "p999_us"), cell(r, "max_us"));
    if (count_of(r, "negative") > 0) {
      out += fmt::format("  ({} negative: clocks not synchronised)", count_of(r, "negative"));
    }
    out += "\n";
  }
  const std::uint64_t periods = count_of(latency, "periods");
  const std::uint64_t without = count_of(latency, "periods_without_fresh_command");
  const auto pct = [&](std::uint64_t n) {
    return periods > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(periods) : 0.0;
  };
  out += fmt::format("periods {}, without a fresh command {} ({:.3f} %)", periods, without,
                     pct(without));
  if (latency.contains("without_fresh_command_by")) {
    const nlohmann::json& by = latency["without_fresh_command_by"];
    out += fmt::format(
        ": late {}, not estimated {}, estimate not answered {}, command not received {}",
        count_of(by, "late"), count_of(by, "estimator"), count_of(by, "controller"),
        count_of(by, "controller_to_plant"));
  }
  out += "\n";
  if (latency.contains("holds")) {
    out += fmt::format("holds (missed command deadlines) {} ({:.3f} %), plant overruns {}\n",
                       count_of(latency, "holds"), pct(count_of(latency, "holds")),
                       count_of(latency, "overruns"));
  }
  return out;
}

}  // namespace amsys::runtime
