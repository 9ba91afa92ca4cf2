#pragma once
// The control loop's latency as the plant sees it, without DDS (docs/architecture.md, "Loop
// latency"). Each hop's writer stamps its wall-clock send time into the message, each reader its
// receipt, and the command carries every stamp of its way back to the plant; from one command
// received at `receive_ns` (the plant's clock) this computes the loop (measurement publish ->
// command receipt, both on the plant's clock: valid without synchronised clocks), the three hops
// and the two services' compute times in between (valid across hosts only with synchronised
// clocks). Per period it counts whether the plant had a fresh command (the answer to its last
// measurement) and, from the gaps in the three counters a command carries (measurement_seq,
// estimate_seq, seq), which service never answered the periods that had none.
//
// The plant service (runtime::PlantLoop) and `amsys-latency loop` use this one computation; the
// JSON it writes is the `latency` entry of a run's metrics.json.

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

// Durations in a fixed-size log-linear histogram: exact below 128 ns, then 64 bins per power of
// two (a bin is at most 1.6 % of its value wide); no allocation per sample.
class LatencyHistogram {
 public:
  static constexpr std::size_t kBins = 128 + 57 * 64;

  // A negative duration (clocks of two hosts not synchronised) is counted apart, not binned.
  void add(std::int64_t ns);
  std::uint64_t count() const { return count_; }
  std::uint64_t negative() const { return negative_; }
  std::int64_t min_ns() const { return min_ns_; }
  std::int64_t max_ns() const { return max_ns_; }
  // Nearest-rank percentile, p in (0, 1]: the middle of the bin that holds it, within min..max.
  double percentile_ns(double p) const;

  // count, min_us, p50_us, p90_us, p99_us, p999_us, max_us (null without samples), and negative
  // when there were any.
  nlohmann::json summary_json() const;
  // [[lower_us, upper_us, count], ...] of the bins that hold samples, for a histogram plot.
  nlohmann::json bins_json() const;

  static std::size_t bin_of(std::uint64_t ns);
  static std::uint64_t bin_lower(std::size_t bin);
  static std::uint64_t bin_width(std::size_t bin);

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::uint64_t negative_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
};

class LoopLatency {
 public:
  // The series, in the order of the loop. The first is the loop; the others add up to it when
  // every clock is the same.
  enum Series : std::uint8_t {
    loop = 0,                 // plant: measurement publish -> command receipt
    plant_to_estimator,       // measurement send -> estimator's receipt
    estimator,                // estimator: measurement receipt -> estimate send
    estimator_to_controller,  // estimate send -> controller's receipt
    controller,               // controller: estimate receipt -> command send
    controller_to_plant,      // command send -> plant's receipt
    kSeriesCount
  };
  static const char* series_name(Series s);

  // A command received at `receive_ns` on the plant's wall clock; `late` when the plant had
  // already published a newer measurement (the command missed its period). Stamps a writer left
  // at 0 (amsys-sim, a peer without them) leave their series out.
  void on_command(const msg::ActuatorCommand& c, std::int64_t receive_ns, bool late);
  // A period ended (the plant stepped). Periods count from the first command on and up to the
  // last one: the start (before the loop is closed) and the end (the controller stopped first)
  // are no periods without a fresh command. So the loop's count is periods - periods without a
  // fresh command + late commands.
  void end_period();
  const LatencyHistogram& series(Series s) const { return series_[s]; }
  std::uint64_t periods() const { return periods_; }
  std::uint64_t periods_without_fresh_command() const { return without_fresh_; }
  std::uint64_t late_commands() const { return late_; }
  // Measurements in between two commands the plant received that no command answered, by who
  // did not: the estimator made no estimate of it (skipped, or it was lost on the way there),
  // the controller answered no estimate of it, or the command never reached the plant.
  std::uint64_t skipped_by_estimator() const { return skipped_estimator_; }
  std::uint64_t skipped_by_controller() const { return skipped_controller_; }
  std::uint64_t lost_to_plant() const { return lost_to_plant_; }

  // The `latency` entry of metrics.json: one summary per series, the period counts, and the
  // histogram bins of every series under "histograms".
  nlohmann::json to_json() const;

 private:
  std::array<LatencyHistogram, kSeriesCount> series_{};
  std::uint64_t periods_ = 0;
  std::uint64_t without_fresh_ = 0;
  std::uint64_t late_ = 0;
  std::uint64_t skipped_estimator_ = 0;
  std::uint64_t skipped_controller_ = 0;
  std::uint64_t lost_to_plant_ = 0;
  std::uint64_t pending_periods_ = 0;  // ended since the last command, none of them answered
  bool period_answered_ = false;       // the period under way has its fresh command
  bool have_last_ = false;
  std::uint64_t last_measurement_seq_ = 0;
  std::uint64_t last_estimate_seq_ = 0;
  std::uint64_t last_command_seq_ = 0;
};

// The table `amsys-latency loop` prints and the plant logs, from LoopLatency::to_json() (or the
// `latency` entry of a metrics.json): one row per series, then the period counts.
std::string latency_table(const nlohmann::json& latency);

}  // namespace amsys::runtime
