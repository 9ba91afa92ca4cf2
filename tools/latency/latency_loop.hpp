#pragma once
// amsys-latency loop: the five services' realtime loop alone (no scenario), each on the vendor and
// core a deployment file gives it (or the flags), for a number of seconds; prints the plant's
// loop latency table (runtime::latency_table, the `latency` entry of a run's metrics.json).
#include <CLI/CLI.hpp>
#include <array>
#include <string>

namespace amsys::latency {

struct LoopOptions {
  std::string deployment;                  // deployment file; empty: the five services, no cores
  std::string dds;                         // vendor of every service (before the per-service ones)
  std::array<std::string, 5> service_dds;  // per service (plant, estimator, planner, controller,
                                           // supervisor); empty: the deployment's or --dds
  double duration_s = 10.0;
  double rate_hz = 1000.0;
  std::string json_file;
  std::string log_dir;  // the services' logs; empty: a fresh folder under /tmp
  std::string log_level = "warn";
  std::string security;  // keystore given to every service (each uses its own identity); empty: off
};

void add_loop_options(CLI::App& loop, LoopOptions& o);
// Runs the loop on DDS domain `domain`; `self` is this executable's path (the services are
// looked up next to it). Exit code: 0 when the plant ran and saw commands, 1 otherwise.
int run_loop(const LoopOptions& o, int domain, const std::string& self);

}  // namespace amsys::latency
