#pragma once

#include <stdexcept>
#include <string>

namespace amsys {

// Bad flags or arguments: the executable prints one line and exits with 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configuration file that cannot be used; the message names file, key and problem. Exit 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Exit codes shared by every executable (docs/architecture.md, "Conventions").
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

}  // namespace amsys
