#pragma once
// How the services report what they refuse or what goes wrong at the control rate: counted
// always, logged by one rule, so that a burst of bad samples cannot flood the log.

#include <cstdint>
#include <string>
#include <utility>

#include "amsys/util/logging.hpp"

namespace amsys::runtime {

// The rule for warnings that can repeat at the control rate: the first and every 100th occurrence
// are logged (every one is counted and reported elsewhere).
constexpr bool worth_logging(std::uint64_t occurrences) {
  return occurrences == 1 || occurrences % 100 == 0;
}

// Counts refused samples of one kind and logs them by worth_logging().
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

}  // namespace amsys::runtime
