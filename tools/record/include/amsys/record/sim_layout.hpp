#pragma once
// The amsys-sim folder layout rebuilt from recorded topics, so that amsys-report reads a recorded
// run exactly as it reads amsys-sim's: DIR/{truth,measurement,estimate,reference,command,dob,
// faults,constraints}.csv through the same writer (amsys/sim/signals.hpp) and, when the scenario
// is known, DIR/metrics.json from the same accumulator (amsys/sim/metrics.hpp).
//
// Step k is assembled from the samples that carry plant step k: Truth and Measurement with seq k,
// StateEstimate, ActuatorCommand and ControllerStatus with measurement_seq k, the Truth of step
// k + 1 (its u_applied tells whether the plant clipped command k), the PlantFaultState in force at
// t_k and the reference sampled at t_k from the trajectory plan in use (taken as the controller
// takes it: a plan, all segment_count segments of one plan_id, replaces the one before). Steps
// leave in seq order.
// What the topics do not carry is NaN: the mixer output before the controller's last guard
// (command.csv *_mix) and the generalized force request (dob.csv tau_des_*).

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/planning/trajectory.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/sim/metrics.hpp"
#include "amsys/sim/signals.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::record {

// The topics the layout is assembled from (short names, as amsys-topic spells them).
inline constexpr std::array<const char*, 7> kSimLayoutTopics = {"truth",
                                                                "measurement",
                                                                "state_estimate",
                                                                "actuator_command",
                                                                "controller_status",
                                                                "plant_fault_state",
                                                                "trajectory"};

struct SimLayoutOptions {
  std::string dir;
  int decimation = 10;  // one CSV row every N steps, as amsys-sim --decimate (metrics: all)
  model::VehicleParams vehicle = model::default_vehicle_params();
  // With a scenario: metrics.json, and the plan starts as the planner's does (hold at the
  // initial ζ from t = 0) until the recorded trajectory says otherwise.
  std::optional<planning::Scenario> scenario;
  // Limits the commands are judged against in metrics.json (Table 1 by default).
  sim::Vec6 u_min = sim::table1_u_min();
  sim::Vec6 u_max = sim::table1_u_max();
  // A step waits at most this many newer steps for its missing parts, then leaves with the
  // parts it has (the others carried from the step before).
  std::uint64_t max_wait_steps = 2000;
  // Lockstep: every step has its controller status (reliable); wait for it like for the other
  // parts. Otherwise (realtime, best effort) a step leaves without it once commands are 50
  // steps ahead.
  bool status_every_step = false;
};

// What went into the layout. Nothing here is a sample the recorder lost but `without_truth`: a
// step written with a part of the step before is one for which no such part was recorded (in
// realtime, mostly one the estimator or the controller made none for: best effort, keep-last 1,
// a busy service answers the newest measurement only).
struct SimLayoutCounts {
  std::uint64_t steps = 0;  // steps written (every one enters the metrics)
  // Not written: steps before the loop's first answer (the plant runs before the estimator and
  // the controller have answered once: nothing to write them with) ...
  std::uint64_t before_first_answer = 0;
  std::uint64_t without_truth = 0;  // ... and steps whose truth never reached the recorder
  // Samples for steps already written: one of a part the step was written without (late), or
  // again of a part it had (a repeat: lockstep re-sends a measurement, and so its estimate and
  // command, when the answer seems lost; the copy is the same sample).
  std::uint64_t late = 0;
  std::uint64_t repeats = 0;
  // Written with the part of the step before, none of their own having been recorded.
  std::uint64_t carried_measurement = 0;
  std::uint64_t carried_estimate = 0;
  std::uint64_t carried_command = 0;
  std::uint64_t carried_status = 0;
  std::uint64_t trajectory_segments = 0;  // received
  nlohmann::json to_json() const;
};

// Fed from the readers' callback threads (thread-safe); finish() writes what is pending.
class SimLayoutWriter {
 public:
  // Creates DIR and the CSV files; throws std::runtime_error naming a file it cannot create.
  explicit SimLayoutWriter(SimLayoutOptions options);
  ~SimLayoutWriter();
  SimLayoutWriter(const SimLayoutWriter&) = delete;
  SimLayoutWriter& operator=(const SimLayoutWriter&) = delete;

  void on(const msg::Truth& m);
  void on(const msg::Measurement& m);
  void on(const msg::StateEstimate& m);
  void on(const msg::ActuatorCommand& m);
  void on(const msg::ControllerStatus& m);
  void on(const msg::PlantFaultState& m);
  void on(const msg::TrajectorySegment& m);

  // Stops taking samples, writes every pending step, closes the files and, with a scenario,
  // writes metrics.json with `run` as its "run" entry (plus these counts). Idempotent. The wall
  // time in metrics.json (and its real_time_factor) is that of the stepping loop: from the first
  // truth sample received to the last; `wall_time_s` only when fewer than two came.
  void finish(nlohmann::json run, double wall_time_s);

  SimLayoutCounts counts() const;

 private:
  struct Slot {
    std::uint64_t seq = 0;
    bool used = false;
    bool has_truth = false, has_measurement = false, has_estimate = false, has_command = false,
         has_status = false;
    msg::Truth truth;
    msg::Measurement measurement;
    msg::StateEstimate estimate;
    msg::ActuatorCommand command;
    msg::ControllerStatus status;
  };
  // nullptr: the step has been written (the sample is counted late or a repeat of `part`).
  Slot* slot_for(std::uint64_t seq, bool Slot::*part);
  bool ready(std::uint64_t seq) const;
  void drain(bool all);
  // Writes step *next_ (or counts why not) and moves on to the next.
  void emit_next();
  // Truth, and each other part either of its own or carried from the step before.
  bool has_every_part(const Slot& s) const;
  void take_parts(const Slot& s);
  void write_step(std::uint64_t seq, const Slot& s);
  // The newest fault state with a stamp not after `stamp_ns`; nominal before any.
  msg::PlantFaultState fault_state_at(std::int64_t stamp_ns);
  // The reference at r.t_s from the plan in use, and the end-effector errors against it.
  void fill_reference(sim::StepRecord& r) const;
  // From the newest controller status; NaN where none has come yet.
  void fill_controller_status(bool fresh_status, sim::StepRecord& r);
  // Whether the plant clipped command `seq` (known from the truth of step seq + 1).
  bool plant_clipped(std::uint64_t seq, const msg::ActuatorCommand& cmd) const;
  void note_seq(std::uint64_t seq);

  SimLayoutOptions options_;
  mutable std::mutex mutex_;
  bool finished_ = false;
  std::int64_t first_truth_ns_ = -1;  // monotonic clock at the first and last truth received
  std::int64_t last_truth_ns_ = -1;
  std::vector<Slot> slots_;
  std::optional<std::uint64_t> next_;  // next step to write
  std::uint64_t newest_ = 0;           // highest step any part has been seen for
  std::uint64_t newest_command_ = 0;

  // Carried from the step before when a part is missing.
  std::optional<msg::Measurement> last_measurement_;
  std::optional<msg::StateEstimate> last_estimate_;
  std::optional<msg::ActuatorCommand> last_command_;
  std::optional<msg::ControllerStatus> last_status_;
  std::uint64_t last_guard_clips_ = 0;
  std::deque<msg::PlantFaultState> fault_states_;  // by stamp; front: the one in force
  runtime::PlanAssembler plan_;  // the plan in use, taken as the controller takes it

  std::unique_ptr<sim::SignalRecorder> files_;
  std::unique_ptr<sim::MetricsAccumulator> metrics_;
  bool metrics_stopped_ = false;  // the run diverged: later steps are not added
  sim::StepRecord record_;
  SimLayoutCounts counts_;
};

}  // namespace amsys::record
