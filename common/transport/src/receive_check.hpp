#pragma once
// The check both backends put in front of their UDP receive (docs/reliability.md, "Malformed
// datagrams on the wire"): rtps_drop_reason and SequenceGuard on every datagram read, a refused
// one counted and logged (the first, then at most once every 5 s) and never given to the vendor.
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>

#include "amsys/transport/rtps_guard.hpp"
#include "amsys/util/system.hpp"

namespace amsys::transport::detail {

// Counts what is dropped and says when to log it: the first one, then at most every 5 s (one
// thread wins each 5 s).
class ThrottledCount {
 public:
  // The count with this drop, and whether to log it now.
  std::pair<std::uint64_t, bool> add(std::int64_t now_ns) {
    const std::uint64_t n = count_.fetch_add(1) + 1;
    std::int64_t last = last_ns_.load();
    const bool log = (n == 1 || now_ns - last >= 5'000'000'000) &&
                     last_ns_.compare_exchange_strong(last, now_ns);
    return {n, log};
  }

 private:
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> last_ns_{0};
};

class ReceiveCheck {
 public:
  // `vendor` starts the log line ("fastdds", "cyclonedds").
  explicit ReceiveCheck(const char* vendor) : vendor_(vendor) {}

  // True when the datagram may reach the vendor's receiver. `source()` names where it came from
  // (called only for a line to log).
  template <class Source>
  bool passes(const std::uint8_t* data, std::size_t size, Source&& source) {
    const std::int64_t now = util::monotonic_ns();
    std::string_view why = rtps_drop_reason(data, size);
    if (why.empty() && sequences_.refuses(data, size, now)) why = "sequence";
    if (why.empty()) return true;
    if (const auto [n, log] = dropped_.add(now); log) {
      spdlog::warn("{}: dropped a malformed datagram from {} ({}); {} so far", vendor_, source(),
                   why == "gap"        ? "a GAP of more than 2^20 samples, which would keep the "
                                         "receive thread busy for a long time"
                   : why == "sequence" ? "a sequence number far ahead of its writer's, which "
                                         "would make its readers drop the real samples"
                                       : "a statistics submessage that would abort Fast DDS's "
                                         "receiver",
                   n);
    }
    return false;
  }

 private:
  const char* vendor_;
  SequenceGuard sequences_;
  ThrottledCount dropped_;
};

}  // namespace amsys::transport::detail
