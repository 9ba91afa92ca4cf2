// amsys-record: records the project's topics into a folder, one CSV per topic, and rebuilds the
// amsys-sim layout (truth.csv, ..., metrics.json) from them so that amsys-report reads a recorded
// run as it reads a simulated one. On SIGINT/SIGTERM it stops taking samples, writes out every
// row taken and closes the files: every sample received before the signal is in them.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>

#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/record/sim_layout.hpp"
#include "amsys/record/topic_csv.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/signals.hpp"
#include "amsys/util/system.hpp"
#include "amsys/util/time.hpp"

namespace {

using namespace amsys;
using namespace amsys::transport;

// DIR/amsys_measurement.csv for amsys/measurement: the topic's DDS name, '/' made '_'.
std::string topic_file_name(const TopicSpec& t) {
  std::string name(t.name);
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  return name + ".csv";
}

std::vector<TopicId> parse_topics(const std::string& list) {
  std::vector<TopicId> out;
  if (list.empty()) {
    for (const TopicSpec& t : all_topics()) out.push_back(t.id);
    return out;
  }
  std::stringstream in(list);
  std::string name;
  std::set<TopicId> seen;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    const auto id = find_topic(name);
    if (!id) throw UsageError("--topics: unknown topic '" + name + "' (see amsys-topic list)");
    if (seen.insert(*id).second) out.push_back(*id);
  }
  if (out.empty()) throw UsageError("--topics: no topic named");
  return out;
}

// The recorder takes what the writers offer: no deadline or liveliness demands of its own, and a
// deep history so that a burst does not overwrite samples before the callback has them.
Qos recorder_qos(const Participant& p, TopicId id) {
  Qos q = p.qos_of(id);
  q.deadline = std::chrono::nanoseconds{0};
  q.liveliness_lease = std::chrono::nanoseconds{0};
  if (q.history_depth > 0 && q.history_depth < 256) q.history_depth = 256;
  return q;
}

struct Failure {
  std::mutex mutex;
  std::string what;
  void set(const std::string& w) {
    {
      std::lock_guard lock(mutex);
      if (what.empty()) what = w;
    }
    util::request_shutdown();
  }
};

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
  std::string out_dir, topics_text, mode = "realtime", scenario_file, vehicle_file;
  std::string profile = "unknown";
  double duration_s = 0.0;
  int decimate = 10;
  bool no_sim_layout = false;
  app.add_option("--out", out_dir, "folder for the CSV files (created)")->required();
  app.add_option("--topics", topics_text,
                 "comma-separated topics to record, e.g. measurement,actuator_command "
                 "(default: all)");
  app.add_option("--mode", mode,
                 "QoS of the control-path topics: realtime, or lockstep (reliable, every sample)")
      ->check(CLI::IsMember({"realtime", "lockstep"}))
      ->capture_default_str();
  app.add_option("--duration", duration_s, "stop after S seconds of wall time (0: on a signal)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--no-sim-layout", no_sim_layout,
               "only the per-topic CSVs, not the amsys-sim layout");
  app.add_option("--scenario", scenario_file,
                 "the run's scenario file: metrics.json is written, phases from its events");
  app.add_option("--vehicle", vehicle_file,
                 "vehicle parameters for the reference end-effector pose (default: "
                 "deploy/config/vehicle.yaml)");
  app.add_option("--decimate", decimate, "sim layout: one row every N steps, as amsys-sim")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--profile", profile, "controller profile of the run, for metrics.json")
      ->capture_default_str();

  return util::run_main(app, argc, argv, options, [&]() -> int {
    util::install_shutdown_handlers();
    // Everything that can be wrong with the arguments is found before DDS starts.
    ParticipantConfig config =
        make_participant_config(options.dds, options.domain, options.dds_interface, "amsys-record");
    config.mode = mode == "lockstep" ? LoopMode::lockstep : LoopMode::realtime;
    const std::vector<TopicId> chosen = parse_topics(topics_text);
    std::optional<planning::Scenario> scenario;
    if (!scenario_file.empty()) scenario = planning::load_scenario(scenario_file);
    if (scenario) {
      config.control_period =
          std::chrono::nanoseconds(util::nanoseconds(scenario->control_period_s()));
    }
    if (vehicle_file.empty()) {
      const std::string def = model::default_vehicle_file(argv[0]);
      if (std::filesystem::exists(def)) vehicle_file = def;
    }
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) throw UsageError("--out: cannot create " + out_dir + ": " + ec.message());

    std::unique_ptr<record::SimLayoutWriter> layout;
    if (!no_sim_layout) {
      record::SimLayoutOptions lo;
      lo.dir = out_dir;
      lo.decimation = decimate;
      lo.vehicle = vehicle_file.empty() ? model::default_vehicle_params()
                                        : model::load_vehicle_params(vehicle_file);
      lo.scenario = scenario;
      // Lockstep: every part of every step comes (reliable, deep histories), if only late
      // behind a repair: wait for it up to a minute of steps rather than carry the step before.
      if (config.mode == LoopMode::lockstep) {
        lo.max_wait_steps = 60000;
        lo.status_every_step = true;
      }
      layout = std::make_unique<record::SimLayoutWriter>(std::move(lo));
    }

    std::set<TopicId> wanted(chosen.begin(), chosen.end());
    std::set<TopicId> readers_for = wanted;
    if (layout) {
      for (const char* name : record::kSimLayoutTopics) readers_for.insert(*find_topic(name));
    }

    auto participant = Participant::create(config);
    Failure failure;
    std::vector<std::unique_ptr<record::TopicFile>> files;
    std::vector<std::shared_ptr<void>> readers;
    for (TopicId id : readers_for) {
      const TopicSpec& spec = topic_spec(id);
      msg::visit_kind(spec.kind, [&]<class T>() {
        record::TopicCsv<T>* file = nullptr;
        if (wanted.count(id) != 0) {
          auto f = std::make_unique<record::TopicCsv<T>>(out_dir + "/" + topic_file_name(spec));
          file = f.get();
          files.push_back(std::move(f));
        }
        record::SimLayoutWriter* sink = layout.get();
        auto on_data = [file, sink, &failure](const T& m) {
          const std::int64_t now = util::monotonic_ns();
          try {
            if (file != nullptr) file->write(m, now);
            if constexpr (requires { sink->on(m); }) {
              if (sink != nullptr) sink->on(m);
            }
          } catch (const std::exception& e) {
            failure.set(e.what());
          }
        };
        // Logged so that a launcher or a test knows when the recorder sees a writer.
        ReaderEvents events;
        events.on_matched = [name = std::string(spec.name)](int writers) {
          spdlog::info("{}: {} writer(s) matched", name, writers);
        };
        readers.push_back(std::shared_ptr<Reader<T>>(participant->reader<T>(
            id, {.on_data = on_data, .events = events}, recorder_qos(*participant, id))));
      });
    }
    std::printf("amsys-record: recording %zu topics to %s (%s mode, domain %d)%s\n", files.size(),
                out_dir.c_str(), mode.c_str(), config.domain,
                layout ? ", with the amsys-sim layout" : "");
    std::fflush(stdout);

    const auto start = std::chrono::steady_clock::now();
    util::wait_for_shutdown(duration_s > 0 ? std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                 std::chrono::duration<double>(duration_s))
                                           : std::chrono::hours(24 * 365 * 10));
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    // Stop taking and write out: after this no callback touches a file.
    for (auto& f : files) f->stop();
    if (layout) {
      nlohmann::json run = {{"source", "amsys-record"},
                            {"profile", profile},
                            {"mode", mode},
                            {"dds", std::string(vendor_name(config.vendor))},
                            {"domain", config.domain},
                            {"faults", true},
                            {"payload", true}};
      if (scenario) {
        run["scenario"] = scenario->name;
        run["scenario_file"] = scenario->file;
        run["seed"] = scenario->seed;
        run["noise"] = scenario->noise.enabled;
        run["control_rate_hz"] = scenario->control_rate_hz;
      }
      run["vehicle_file"] = vehicle_file.empty() ? "built-in" : vehicle_file;
      layout->finish(run, wall_s);
    }
    readers.clear();

    for (const auto& f : files) {
      spdlog::info("{}: {} rows", f->path(), f->rows());
    }
    if (layout) {
      const record::SimLayoutCounts c = layout->counts();
      spdlog::info(
          "sim layout: {} steps ({} skipped, {} late samples, carried: measurement {}, "
          "estimate {}, command {}, status {})",
          c.steps, c.skipped, c.late, c.carried_measurement, c.carried_estimate, c.carried_command,
          c.carried_status);
    }
    if (!failure.what.empty()) {
      std::fprintf(stderr, "amsys-record: error: %s\n", failure.what.c_str());
      return kExitFailure;
    }
    return kExitOk;
  });
}
