#pragma once
// The supervisor service at message level: what it hears of each service (samples with their
// writers' timestamps, deadline and liveliness events) goes to the HealthTracker, the estimate,
// the command and the controller status to the FaultDiagnoser; every tick (10 Hz) it answers with
// one Health sample per service and the FaultDiagnosis, and says in words what changed. It is not
// in the control loop: nothing it publishes is fed back to the controller.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "amsys/model/params.hpp"
#include "amsys/runtime/diagnosis.hpp"
#include "amsys/runtime/health.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

class SupervisorNode {
 public:
  // `end_s` (> 0): plant time at which the streams stop by design (the scenario's end); deadline
  // events from then on are not misses.
  SupervisorNode(const model::VehicleParams& vehicle, const HealthOptions& health, double end_s);

  // `now_s`: this process's monotonic clock; `source_s`: the writer's clock at the write.
  void on_measurement(const msg::Measurement& m, double now_s, double source_s);
  void on_estimate(const msg::StateEstimate& e, double now_s, double source_s);
  void on_command(const msg::ActuatorCommand& c, double now_s, double source_s);
  void on_segment(const msg::TrajectorySegment& s, double now_s);
  void on_plant_state(const msg::PlantFaultState& s);
  void on_status(const msg::ControllerStatus& s);
  void on_deadline_missed(msg::ServiceId s, double now_s);
  void on_liveliness(msg::ServiceId s, int alive_writers, double now_s);

  struct Report {
    std::array<msg::Health, kServiceCount> health{};
    msg::FaultDiagnosis diagnosis{};
    std::vector<std::string> info;      // lines to log: health changes, faults withdrawn
    std::vector<std::string> warnings;  // lines to log: faults diagnosed
  };
  // One tick at `now_s`: the samples to publish and what changed since the last tick.
  const Report& tick(double now_s);

  // Where each service runs (by ServiceId; "" unknown), e.g. "amsys-vehicle": with it, services
  // that fall silent together with every other service of their host are reported as that host
  // silent (a cut link or the host down), and services of a reachable host that fall silent
  // because their input did as waiting for it (docs/services-tools.md, "amsys-supervisor").
  void set_hosts(const std::array<std::string, kServiceCount>& hosts) { hosts_ = hosts; }

  // The supervisor's last words: the misses it counted and those it took back.
  std::string summary(double now_s);

  double plant_time_s() const;
  bool scenario_over() const { return end_s_ > 0 && plant_time_s() >= end_s_; }
  // The plant has been heard of since the start.
  bool plant_seen() const { return plant_seen_; }
  HealthTracker& health() { return health_; }
  const FaultDiagnoser& diagnoser() const { return diagnoser_; }

 private:
  model::VehicleParams vehicle_;
  HealthTracker health_;
  FaultDiagnoser diagnoser_;
  double end_s_;
  std::int64_t plant_ns_ = 0;
  model::Vec8 q_hat_ = model::Vec8::Zero();
  model::Vec6 u_ = model::Vec6::Zero();
  bool payload_ = false;
  double payload_kg_ = 0.0;
  bool have_estimate_ = false, have_command_ = false;
  std::uint64_t seq_ = 0;
  std::array<msg::HealthState, kServiceCount> last_level_{};
  std::array<bool, 6> reported_{};
  bool plant_seen_ = false;
  // The controller's heading authority as its last status said (docs/control.md §9.5): below 1
  // its Health is degraded, "heading given up: rotors saturated".
  double heading_authority_ = 1.0;
  Report report_;
  // Silence of several services at once, and the plant's failsafe as it last reported it.
  void judge_silence(double now_s);
  std::array<std::string, kServiceCount> hosts_{};
  std::string silence_;             // the last silence reported ("" none)
  double plant_silent_since_ = -1;  // monotonic s; < 0: the plant is heard
  double last_measurement_s_ = -1;
  double plant_gap_s_ = 0;  // the last silence of the plant, from sample to sample
  bool plant_back_pending_ = false;
  double now_s_ = 0;
  std::uint8_t failsafe_ = 0;
  std::int64_t failsafe_stamp_ns_ = 0;  // the stamp of the last fault state
  std::uint32_t plant_missed_ = 0;
  std::uint32_t plant_missed_before_ = 0;  // at the start of the plant's last silence
  // Input samples each service says it refused (by ServiceId): the highest count of its present
  // run (a lower one is a reordered or foreign sample, or after a loss of liveliness a restarted
  // service), the counts of its earlier runs, and the total last told in words.
  struct Refusals {
    std::uint64_t run = 0, earlier = 0, told = 0;
    double next_tell_s = 0;   // said at most once a second
    bool after_loss = false;  // liveliness was lost: the next count may be a new run's
    std::uint64_t total() const { return earlier + run; }
  };
  std::array<Refusals, kServiceCount> refused_{};
  void note_refused(msg::ServiceId s, std::uint32_t count);
};

}  // namespace amsys::runtime
