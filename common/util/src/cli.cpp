#include "amsys/util/cli.hpp"

#include <cstdio>
#include <exception>

#include "amsys/util/errors.hpp"
#include "amsys/util/logging.hpp"

namespace amsys::util {

void add_common_options(CLI::App& app, CommonOptions& options, const std::string& config_help) {
  app.add_option("--dds", options.dds,
                 "DDS vendor: fastdds or cyclonedds (default: $AMSYS_DDS, else fastdds)");
  app.add_option("--domain", options.domain, "DDS domain id, 0-232")->capture_default_str();
  if (!config_help.empty()) app.add_option("--config", options.config, config_help);
  app.add_option("--dds-interface", options.dds_interface,
                 "network interface name or IPv4 address DDS may use (default: loopback only)");
  app.add_option("--dds-peers", options.dds_peers,
                 "static peers 'a;b' (addresses or host names): unicast discovery to these only, "
                 "multicast off (default: $AMSYS_STATIC_PEERS, else multicast on a named "
                 "interface)");
  app.add_option("--security", options.security,
                 "DDS Security: the keystore folder made by amsys-security (docs/security.md); "
                 "default: no security");
  app.add_option("--security-identity", options.security_identity,
                 "with --security: the identity to use from the keystore (default: this "
                 "executable's own, as deploy/security/policy.yaml names it)");
  add_log_option(app, options);
}

void add_log_option(CLI::App& app, CommonOptions& options) {
  app.add_option("--log-level", options.log_level,
                 "trace, debug, info, warn, error, critical or off")
      ->capture_default_str();
}

int run_main(CLI::App& app, int argc, char** argv, const CommonOptions& options,
             const std::function<int()>& body) {
  const std::string name = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s (see --help)\n", name.c_str(), e.what());
    return kExitUsage;
  }
  try {
    setup_logging(name, options.log_level);
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return kExitUsage;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return kExitFailure;
  }
}

}  // namespace amsys::util
