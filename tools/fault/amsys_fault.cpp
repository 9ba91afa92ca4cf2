// amsys-fault: inject and clear actuator faults, attach and release the payload, and show what the
// plant applies. Checks every argument before it touches DDS, waits for a plant to match, publishes
// reliably and waits for the plant's fault state to echo the command id.
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>

#include "amsys/transport/message_json.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/signals.hpp"
#include "fault_cli.hpp"

namespace {

using namespace amsys;
using namespace amsys::transport;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// The plant's fault state as it arrives (transient-local: the current one comes at once).
class FaultStateWatch {
 public:
  explicit FaultStateWatch(Participant& p)
      : reader_(p.reader<msg::PlantFaultState>(TopicId::plant_fault_state,
                                               {.on_data = [this](const msg::PlantFaultState& s) {
                                                 {
                                                   std::lock_guard lock(mutex_);
                                                   latest_ = s;
                                                 }
                                                 changed_.notify_all();
                                               }})) {}

  // Waits for a state that satisfies `done`; nullopt on timeout or Ctrl-C.
  template <class Pred>
  std::optional<msg::PlantFaultState> wait(std::chrono::nanoseconds timeout, Pred done) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    std::unique_lock lock(mutex_);
    while (true) {
      if (latest_ && done(*latest_)) return latest_;
      const auto now = std::chrono::steady_clock::now();
      if (util::shutdown_requested() || now >= end) return std::nullopt;
      changed_.wait_until(lock, std::min(end, now + std::chrono::milliseconds(50)));
    }
  }

  std::optional<msg::PlantFaultState> latest() {
    std::lock_guard lock(mutex_);
    return latest_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<msg::PlantFaultState> latest_;
  std::unique_ptr<Reader<msg::PlantFaultState>> reader_;
};

int fail(const std::string& why) {
  std::fprintf(stderr, "amsys-fault: error: %s\n", why.c_str());
  return kExitFailure;
}

template <class T>
int publish_and_confirm(const ParticipantConfig& config, TopicId topic, T sample,
                        double timeout_s) {
  auto participant = Participant::create(config);
  FaultStateWatch watch(*participant);
  auto writer = participant->writer<T>(topic);
  if (!writer->wait_for_match(seconds(timeout_s))) {
    char why[160];
    std::snprintf(why, sizeof why, "no plant on domain %d (nothing reads %s after %.1f s)",
                  config.domain, std::string(topic_spec(topic).name).c_str(), timeout_s);
    return fail(why);
  }
  if (const auto now = watch.latest()) sample.stamp_ns = now->stamp_ns;  // best plant time known
  writer->write(sample);
  const std::uint32_t id = sample.command_id;
  const auto state = watch.wait(
      seconds(timeout_s), [id](const msg::PlantFaultState& s) { return s.last_command_id == id; });
  if (!state) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "the plant on domain %d did not confirm command %u within %.1f s", config.domain,
                  id, timeout_s);
    return fail(why);
  }
  std::printf("%s\n", fault::describe_confirmation(sample, *state).c_str());
  return kExitOk;
}

int show_status(const ParticipantConfig& config, double timeout_s, bool json) {
  auto participant = Participant::create(config);
  FaultStateWatch watch(*participant);
  const auto state =
      watch.wait(seconds(timeout_s), [](const msg::PlantFaultState&) { return true; });
  if (!state) {
    char why[160];
    std::snprintf(why, sizeof why, "no plant fault state on domain %d within %.1f s", config.domain,
                  timeout_s);
    return fail(why);
  }
  if (json) {
    std::printf("%s\n", to_json(*state).dump().c_str());
  } else {
    std::fputs(fault::describe_state(*state).c_str(), stdout);
  }
  return kExitOk;
}

// The subcommands' flags as CLI11 fills them, and the handles that tell which were given.
struct FaultFlags {
  fault::InjectArgs inject_args;
  std::string at_text;
  CLI::App* inject = nullptr;
  CLI::Option* at = nullptr;

  fault::ClearArgs clear_args;
  std::string clear_actuator;
  CLI::App* clear = nullptr;
  CLI::Option* clear_one = nullptr;

  fault::PayloadArgs payload_args;
  std::string attach_text;
  CLI::Option* attach = nullptr;

  bool json = false;
  CLI::App* status = nullptr;
};

void add_inject_command(CLI::App& app, FaultFlags& f) {
  f.inject = app.add_subcommand("inject", "inject a loss of efficiency into one actuator");
  f.inject->add_option("--actuator", f.inject_args.actuator, "rotor1..rotor4, joint1, joint2")
      ->required();
  f.inject
      ->add_option("--loss", f.inject_args.loss,
                   "fraction of efficiency lost, 0..1 (0.3: 70 % of nominal)")
      ->required();
  f.inject
      ->add_option("--drag-ratio-gain", f.inject_args.drag_ratio_gain,
                   "factor on the rotor's drag ratio gamma (rotors only)")
      ->capture_default_str();
  f.at = f.inject->add_option("--at", f.at_text,
                              "plant time in seconds at which it starts (default: at once)");
  f.inject
      ->add_option("--ramp", f.inject_args.ramp,
                   "seconds of linear ramp to the full loss (0: abrupt)")
      ->capture_default_str();
  f.inject
      ->add_option("--duration", f.inject_args.duration,
                   "seconds the fault stays, then nominal again (0: until cleared)")
      ->capture_default_str();
}

void add_clear_command(CLI::App& app, FaultFlags& f) {
  f.clear = app.add_subcommand("clear", "clear the fault of one actuator or of all");
  f.clear_one =
      f.clear->add_option("--actuator", f.clear_actuator, "rotor1..rotor4, joint1, joint2");
  auto* all = f.clear->add_flag("--all", f.clear_args.all, "clear every actuator fault");
  f.clear_one->excludes(all);
}

void add_payload_command(CLI::App& app, FaultFlags& f) {
  auto* payload = app.add_subcommand("payload", "attach or release the payload");
  f.attach = payload->add_option("--attach", f.attach_text, "attach a payload of KG kg");
  auto* release = payload->add_flag("--release", f.payload_args.release, "release the payload");
  f.attach->excludes(release);
}

void add_status_command(CLI::App& app, FaultFlags& f) {
  f.status = app.add_subcommand("status", "print the plant's current fault state");
  f.status->add_flag("--json", f.json, "one compact JSON object");
}

int run_command(FaultFlags& f, const util::CommonOptions& options,
                const std::string& timeout_text) {
  util::install_shutdown_handlers();
  // Everything is checked before any DDS entity exists: a bad value publishes nothing.
  const double timeout_s = fault::parse_timeout(timeout_text);
  ParticipantConfig config = make_participant_config(
      options.dds, options.domain, options.dds_interface, "amsys-fault", options.dds_peers);
  config.security = security_config(options.security, options.security_identity, "operator");
  if (*f.status) return show_status(config, timeout_s, f.json);
  const std::uint32_t id = fault::random_command_id();
  if (*f.inject) {
    if (*f.at) f.inject_args.at = f.at_text;
    const msg::FaultCommand c = fault::build_inject(f.inject_args, id);
    return publish_and_confirm(config, TopicId::fault_command, c, timeout_s);
  }
  if (*f.clear) {
    if (*f.clear_one) f.clear_args.actuator = f.clear_actuator;
    const msg::FaultCommand c = fault::build_clear(f.clear_args, id);
    return publish_and_confirm(config, TopicId::fault_command, c, timeout_s);
  }
  if (*f.attach) f.payload_args.attach_kg = f.attach_text;
  const msg::PayloadEvent e = fault::build_payload(f.payload_args, id);
  return publish_and_confirm(config, TopicId::payload_event, e, timeout_s);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Injects and clears actuator faults and payload events on a running plant, and shows what "
      "the plant applies. Exit 0 once the plant confirms, 1 when no plant answers within "
      "--timeout, 2 on a bad argument (nothing is published then).",
      "amsys-fault"};
  app.require_subcommand(1);
  app.fallthrough();
  util::CommonOptions options;
  util::add_common_options(app, options, "");
  std::string timeout_text = "5";
  app.add_option("--timeout", timeout_text,
                 "seconds to wait for a plant to match and again for its confirmation")
      ->capture_default_str();

  FaultFlags flags;
  add_inject_command(app, flags);
  add_clear_command(app, flags);
  add_payload_command(app, flags);
  add_status_command(app, flags);

  return util::run_main(app, argc, argv, options,
                        [&]() -> int { return run_command(flags, options, timeout_text); });
}
