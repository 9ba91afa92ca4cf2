#pragma once
// Shared by the service mains: Eigen <-> message arrays, time, participant set-up.
#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "amsys/services/service_options.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/system.hpp"
#include "amsys/util/time.hpp"

namespace amsys::services {

using amsys::kExitFailure;
using amsys::kExitOk;

template <int N>
std::array<double, N> to_array(const Eigen::Matrix<double, N, 1>& v) {
  std::array<double, N> a{};
  for (int i = 0; i < N; ++i) a[static_cast<std::size_t>(i)] = v[i];
  return a;
}

template <int N>
Eigen::Matrix<double, N, 1> to_vector(const std::array<double, N>& a) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = a[static_cast<std::size_t>(i)];
  return v;
}

// Stamps and seconds (amsys/util/time.hpp).
using util::nanoseconds;
using util::plant_seconds;
using util::seconds;
inline double wall_s() {
  return static_cast<double>(util::monotonic_ns()) * 1e-9;
}

// A sample's source timestamp (the writer's clock at the write) in seconds.
inline double source_seconds(const transport::SampleInfo& info) {
  return static_cast<double>(info.source_ns) * 1e-9;
}

// Every value finite (no NaN, no Inf): what a service accepts from the wire.
template <std::size_t N>
bool all_finite(const std::array<double, N>& a) {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// The rule for warnings that can repeat at the control rate: the first and every 100th occurrence
// are logged (every one is counted and reported elsewhere), so that a burst does not flood the log.
constexpr bool worth_logging(std::uint64_t occurrences) {
  return occurrences == 1 || occurrences % 100 == 0;
}

// Counts refused samples of one kind and logs them by worth_logging(), so a flood of bad samples
// cannot flood the log.
class RefusalCounter {
 public:
  explicit RefusalCounter(std::string what) : what_(std::move(what)) {}
  template <class... Args>
  void refuse(spdlog::format_string_t<Args...> reason, Args&&... args) {
    ++count_;
    if (worth_logging(count_)) {
      spdlog::warn("refused {}: {} (refused so far: {})", what_,
                   fmt::format(reason, std::forward<Args>(args)...), count_);
    }
  }
  std::uint64_t count() const { return count_; }

 private:
  std::string what_;
  std::uint64_t count_ = 0;
};

inline std::unique_ptr<transport::Participant> make_participant(const ServiceOptions& o,
                                                                const std::string& name,
                                                                double control_period_s) {
  apply_scheduling(o);
  transport::ParticipantConfig config = transport::make_participant_config(
      o.common.dds, o.common.domain, o.common.dds_interface, name);
  config.mode = o.lockstep() ? transport::LoopMode::lockstep : transport::LoopMode::realtime;
  config.control_period = std::chrono::nanoseconds(nanoseconds(control_period_s));
  return transport::Participant::create(config);
}

}  // namespace amsys::services
