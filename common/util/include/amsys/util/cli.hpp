#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace amsys::util {

// Flags every executable takes (docs/architecture.md, "Conventions").
struct CommonOptions {
  std::string dds;     // fastdds | cyclonedds; empty: AMSYS_DDS, else the default vendor
  int domain = 0;      // DDS domain id
  std::string config;  // YAML file; meaning depends on the executable
  std::string log_level = "info";
  std::string dds_interface;      // empty: loopback only
  std::string dds_peers;          // "a;b": unicast discovery to these; empty: $AMSYS_STATIC_PEERS
  std::string security;           // DDS Security keystore folder; empty: no security
  std::string security_identity;  // identity in it; empty: the executable's own
};

// Adds --dds, --domain, --config, --log-level, --dds-interface, --dds-peers, --security and
// --security-identity to `app`.
// `config_help` says what --config is for this executable; empty omits the flag.
void add_common_options(CLI::App& app, CommonOptions& options, const std::string& config_help);

// Adds only --log-level (for tools that never touch DDS).
void add_log_option(CLI::App& app, CommonOptions& options);

// Parses the command line and runs `body`, turning every failure into the project's exit codes:
// --help prints and returns 0; bad usage or config prints one line "NAME: error: ..." and returns
// 2; any other exception prints one line and returns 1. Logging is set up from --log-level first.
int run_main(CLI::App& app, int argc, char** argv, const CommonOptions& options,
             const std::function<int()>& body);

}  // namespace amsys::util
