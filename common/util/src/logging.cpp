#include "amsys/util/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "amsys/util/errors.hpp"

namespace amsys::util {

void setup_logging(const std::string& program, const std::string& level) {
  const spdlog::level::level_enum parsed = spdlog::level::from_str(level);
  // from_str maps unknown names to "off"; only the word "off" may mean off.
  if (parsed == spdlog::level::off && level != "off") {
    throw UsageError("unknown --log-level '" + level +
                     "' (trace, debug, info, warn, error, critical, off)");
  }
  auto logger = spdlog::get(program);
  if (!logger) logger = spdlog::stderr_color_mt(program);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  logger->set_level(parsed);
  spdlog::set_default_logger(logger);
}

}  // namespace amsys::util
