// amsys-record: records the project's topics into a folder, one CSV per topic, and rebuilds the
// amsys-sim layout (truth.csv, ..., metrics.json) from them so that amsys-report reads a recorded
// run as it reads a simulated one. On SIGINT/SIGTERM it stops taking samples, writes out every
// row taken and closes the files: every sample received before the signal is in them.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/record/recorder.hpp"
#include "amsys/record/sim_layout.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/signals.hpp"
#include "amsys/util/time.hpp"

namespace {

using namespace amsys;
using namespace amsys::transport;

struct RecordFlags {
  std::string out_dir, topics_text, mode = "realtime", scenario_file, vehicle_file;
  std::string profile = "unknown";
  double duration_s = 0.0;
  int decimate = 10;
  bool no_sim_layout = false;
};

void add_record_options(CLI::App& app, RecordFlags& f) {
  app.add_option("--out", f.out_dir, "folder for the CSV files (created)")->required();
  app.add_option("--topics", f.topics_text,
                 "comma-separated topics to record, e.g. measurement,actuator_command "
                 "(default: all)");
  app.add_option("--mode", f.mode,
                 "QoS of the control-path topics: realtime, or lockstep (reliable, every sample)")
      ->check(CLI::IsMember({"realtime", "lockstep"}))
      ->capture_default_str();
  app.add_option("--duration", f.duration_s, "stop after S seconds of wall time (0: on a signal)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--no-sim-layout", f.no_sim_layout,
               "only the per-topic CSVs, not the amsys-sim layout");
  app.add_option("--scenario", f.scenario_file,
                 "the run's scenario file: metrics.json is written, phases from its events");
  app.add_option("--vehicle", f.vehicle_file,
                 "vehicle parameters for the reference end-effector pose (default: "
                 "deploy/config/vehicle.yaml)");
  app.add_option("--decimate", f.decimate, "sim layout: one row every N steps, as amsys-sim")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--profile", f.profile, "controller profile of the run, for metrics.json")
      ->capture_default_str();
}

std::unique_ptr<record::SimLayoutWriter> make_layout(
    const RecordFlags& f, const std::optional<planning::Scenario>& scenario, LoopMode mode) {
  record::SimLayoutOptions lo;
  lo.dir = f.out_dir;
  lo.decimation = f.decimate;
  lo.vehicle = f.vehicle_file.empty() ? model::default_vehicle_params()
                                      : model::load_vehicle_params(f.vehicle_file);
  lo.scenario = scenario;
  // Lockstep: every part of every step comes (reliable, deep histories), if only late
  // behind a repair: wait for it up to a minute of steps rather than carry the step before.
  if (mode == LoopMode::lockstep) {
    lo.max_wait_steps = 60000;
    lo.status_every_step = true;
  }
  return std::make_unique<record::SimLayoutWriter>(std::move(lo));
}

// The "run" entry of metrics.json.
nlohmann::json run_entry(const RecordFlags& f, const ParticipantConfig& config,
                         const std::optional<planning::Scenario>& scenario) {
  nlohmann::json run = {
      {"source", "amsys-record"}, {"profile", f.profile},
      {"mode", f.mode},           {"dds", std::string(vendor_name(config.vendor))},
      {"domain", config.domain},  {"faults", true},
      {"payload", true}};
  if (scenario) {
    run["scenario"] = scenario->name;
    run["scenario_file"] = scenario->file;
    run["seed"] = scenario->seed;
    run["noise"] = scenario->noise.enabled;
    run["control_rate_hz"] = scenario->control_rate_hz;
  }
  run["vehicle_file"] = f.vehicle_file.empty() ? "built-in" : f.vehicle_file;
  return run;
}

void log_layout_counts(const record::SimLayoutCounts& c) {
  spdlog::info(
      "sim layout: {} steps written; not written: {} before the loop's first answer, {} whose "
      "truth was not received; {} late samples, {} repeated; written with the part of the step "
      "before, none of their own recorded (in realtime mostly none made: a busy service answers "
      "the newest measurement only): measurement {}, estimate {}, command {}, status {}",
      c.steps, c.before_first_answer, c.without_truth, c.late, c.repeats, c.carried_measurement,
      c.carried_estimate, c.carried_command, c.carried_status);
}

// Waits for a signal or --duration, writing out the CSVs every second meanwhile (a SIGKILL then
// loses at most the last second of rows, and never leaves half a row); returns the wall time
// waited in seconds.
double wait_for_end(double duration_s, record::TopicRecorder& recorder) {
  const auto start = std::chrono::steady_clock::now();
  const auto end = duration_s > 0 ? start + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::duration<double>(duration_s))
                                  : std::chrono::steady_clock::time_point::max();
  while (true) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= end) break;
    const auto tick =
        std::min<std::chrono::steady_clock::duration>(end - now, std::chrono::seconds(1));
    if (util::wait_for_shutdown(tick)) break;
    recorder.flush_files();
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Lockstep: waits until every reader but the held-back one has a writer, then opens that one (not
// when a signal or the end of --duration comes first).
void wait_for_writers(record::TopicRecorder& recorder, double duration_s) {
  const auto start = std::chrono::steady_clock::now();
  auto next_note = start + std::chrono::seconds(5);
  while (true) {
    if (duration_s > 0 &&
        std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(duration_s)) {
      spdlog::warn("lockstep: --duration over before every recorded topic had its writer");
      return;
    }
    const std::vector<std::string> missing = recorder.topics_without_writer();
    if (missing.empty()) break;
    if (std::chrono::steady_clock::now() >= next_note) {
      std::string names;
      for (const std::string& n : missing) names += (names.empty() ? "" : ", ") + n;
      spdlog::info("lockstep: waiting for a writer of {} before joining truth", names);
      next_note += std::chrono::seconds(5);
    }
    if (util::wait_for_shutdown(std::chrono::milliseconds(10))) return;
  }
  recorder.open_held_back();
  spdlog::info("lockstep: every recorded topic has its writer; truth reader open");
}

int record_topics(RecordFlags& f, const util::CommonOptions& options, const char* argv0) {
  util::install_shutdown_handlers();
  // Everything that can be wrong with the arguments is found before DDS starts.
  ParticipantConfig config = make_participant_config(
      options.dds, options.domain, options.dds_interface, "amsys-record", options.dds_peers);
  config.security = security_config(options.security, options.security_identity, "observer");
  config.mode = f.mode == "lockstep" ? LoopMode::lockstep : LoopMode::realtime;
  const std::vector<TopicId> chosen = record::parse_topics(f.topics_text);
  std::optional<planning::Scenario> scenario;
  if (!f.scenario_file.empty()) scenario = planning::load_scenario(f.scenario_file);
  if (scenario) {
    config.control_period =
        std::chrono::nanoseconds(util::nanoseconds(scenario->control_period_s()));
  }
  if (f.vehicle_file.empty()) {
    const std::string def = model::default_vehicle_file(argv0);
    if (std::filesystem::exists(def)) f.vehicle_file = def;
  }
  std::error_code ec;
  std::filesystem::create_directories(f.out_dir, ec);
  if (ec) throw UsageError("--out: cannot create " + f.out_dir + ": " + ec.message());
  std::unique_ptr<record::SimLayoutWriter> layout;
  if (!f.no_sim_layout) layout = make_layout(f, scenario, config.mode);

  auto participant = Participant::create(config);
  // Lockstep: the plant starts once the truth readers it is told of have matched. The recorder's
  // appears only when every other topic of the layout has its writer, so that no writer's first
  // samples leave its history before the recorder is known to it.
  const bool hold_truth = layout && config.mode == LoopMode::lockstep;
  record::TopicRecorder recorder(*participant, chosen, f.out_dir, layout.get(),
                                 hold_truth ? std::optional(TopicId::truth) : std::nullopt);
  std::printf("amsys-record: recording %zu topics to %s (%s mode, domain %d)%s\n", chosen.size(),
              f.out_dir.c_str(), f.mode.c_str(), config.domain,
              layout ? ", with the amsys-sim layout" : "");
  std::fflush(stdout);
  const auto recording_start = std::chrono::steady_clock::now();
  if (hold_truth) wait_for_writers(recorder, f.duration_s);
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - recording_start).count();
  const double wall_s =
      waited_s +
      wait_for_end(f.duration_s > 0 ? std::max(f.duration_s - waited_s, 1e-9) : 0, recorder);

  recorder.stop_files();
  if (layout) layout->finish(run_entry(f, config, scenario), wall_s);
  recorder.close_readers();
  recorder.log_rows();
  if (layout) log_layout_counts(layout->counts());
  if (const std::string why = recorder.failure(); !why.empty()) {
    std::fprintf(stderr, "amsys-record: error: %s\n", why.c_str());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Records amsys topics into --out: one CSV per topic (amsys_<topic>.csv, header with units, "
      "plus recv_ns, the monotonic receive time) and the amsys-sim layout (truth.csv, "
      "measurement.csv, ..., and metrics.json with --scenario) that amsys-report reads. Stops on "
      "SIGINT/SIGTERM or after --duration with every received sample written.",
      "amsys-record"};
  util::CommonOptions options;
  util::add_common_options(app, options, "");
  RecordFlags flags;
  add_record_options(app, flags);
  return util::run_main(app, argc, argv, options,
                        [&]() -> int { return record_topics(flags, options, argv[0]); });
}
