#pragma once

#include <spdlog/spdlog.h>
#include <string>

namespace amsys::util {

// One logging set-up for every executable: messages go to stderr with the executable's name.
// Throws UsageError on an unknown level (trace, debug, info, warn, error, critical, off).
void setup_logging(const std::string& program, const std::string& level);

}  // namespace amsys::util
