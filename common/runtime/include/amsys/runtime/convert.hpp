#pragma once
// The one place that converts between the messages on the wire (amsys/transport/messages.hpp:
// plain structs, no DDS) and the core types of common/ (model, planning, control). The services
// and amsys-sim use these same functions, so a value takes the same path in process as over DDS
// (docs/architecture.md, "One diagram: services and amsys-sim").
//
// Times travel as integer nanoseconds and come back by division (amsys/util/time.hpp), so whole
// and decimal seconds of a scenario file come back bit for bit (60 s stays 60.0).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string_view>
#include <vector>

#include "amsys/control/controller.hpp"
#include "amsys/estimation/estimator.hpp"
#include "amsys/model/faults.hpp"
#include "amsys/model/params.hpp"
#include "amsys/model/plant.hpp"
#include "amsys/planning/planner.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/planning/trajectory.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

// --- Eigen <-> message arrays ---

template <int N>
std::array<double, N> to_array(const Eigen::Matrix<double, N, 1>& v) {
  std::array<double, N> a{};
  for (int i = 0; i < N; ++i) a[static_cast<std::size_t>(i)] = v[i];
  return a;
}

template <int N>
Eigen::Matrix<double, N, 1> to_vector(const std::array<double, N>& a) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = a[static_cast<std::size_t>(i)];
  return v;
}

// A rotation on the wire: nine values, row by row.
msg::F64x9 rotation_to_array(const Eigen::Matrix3d& r);
Eigen::Matrix3d rotation_from_array(const msg::F64x9& a);

// Every value finite (no NaN, no Inf): what a service accepts from the wire.
template <std::size_t N>
bool all_finite(const std::array<double, N>& a) {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// --- names of the message codes, for logs ---

std::string_view failsafe_name(msg::FailsafeState s);
std::string_view health_name(msg::HealthState s);
std::string_view service_name(msg::ServiceId s);
inline constexpr int kServiceCount = 5;

// --- the scenario's schedule ---

// What a scenario asks of the running system, as the messages that carry it: the task goals for
// the planner, the fault commands and payload events for the plant, in the scenario's order,
// with command ids from 1001 and one seq across all three. The supervisor publishes them; amsys-
// sim hands them to its nodes.
struct Schedule {
  std::vector<msg::TaskGoal> goals;
  std::vector<msg::FaultCommand> faults;
  std::vector<msg::PayloadEvent> payloads;
};
Schedule scenario_schedule(const planning::Scenario& scenario, bool with_faults = true,
                           bool with_payload = true);

// --- goals and trajectories ---

// A goal with start_ns < 0 means "now": half a second after plant time `now_s`.
planning::TaskGoal goal_from_message(const msg::TaskGoal& m, double now_s);

// The segment's own fields (times, boundary states); the plan fields (plan_id, segment_id,
// segment_count) and seq/stamp_ns are the caller's.
void fill_segment(msg::TrajectorySegment& out, const planning::TrajectorySegment& s);
planning::TrajectorySegment segment_from_message(const msg::TrajectorySegment& m);

// A whole trajectory as plan `plan_id`: one message per segment, seq counted on from `seq`.
std::vector<msg::TrajectorySegment> plan_messages(const planning::Trajectory& trajectory,
                                                  std::uint32_t plan_id, std::uint64_t& seq,
                                                  std::int64_t stamp_ns);

// Plans back from their segments, as the controller and the recorder take them: a plan (all
// segment_count segments of one plan_id) replaces the one in use once complete; a plan older than
// the one in use is ignored; a plan whose segments do not form a trajectory is dropped.
class PlanAssembler {
 public:
  PlanAssembler() = default;
  // The trajectory in use before any plan arrives (the recorder: the hold at the start).
  explicit PlanAssembler(planning::Trajectory initial) : trajectory_(std::move(initial)) {}

  // True when this segment completed a newer plan, which is now in use.
  bool add(const msg::TrajectorySegment& m);
  const planning::Trajectory& trajectory() const { return trajectory_; }
  std::uint32_t plan_id() const { return plan_id_; }  // 0: none yet
  std::uint64_t segments_received() const { return received_; }
  std::uint64_t plans_dropped() const { return dropped_; }

 private:
  planning::Trajectory trajectory_;
  std::uint32_t plan_id_ = 0;
  std::uint64_t received_ = 0;
  std::uint64_t dropped_ = 0;
  std::map<std::uint32_t, std::map<std::uint32_t, msg::TrajectorySegment>> partial_;
};

// --- faults ---

// The plant's fault spec of an inject command (action FaultAction::inject); "at once" (at_ns < 0)
// starts at plant time `now_s`. Not validated here: model::validate_fault does that.
model::FaultSpec fault_spec(const msg::FaultCommand& c, double now_s);

// --- the plant's outputs ---

msg::Measurement measurement_message(const model::PlantSample& y);
// The truth of a sample: true q, q̇, the end-effector pose (FK of the vehicle) and u applied.
msg::Truth truth_message(const model::VehicleParams& vehicle, const model::PlantSample& y);

// --- the estimator's and the controller's outputs ---

msg::StateEstimate estimate_message(std::uint64_t seq, const msg::Measurement& answered,
                                    const estimation::StateEstimate& estimate);
msg::ActuatorCommand command_message(std::uint64_t seq, const msg::StateEstimate& answered,
                                     const control::ControllerOutput& out);
msg::ControllerStatus status_message(std::uint64_t seq, const msg::StateEstimate& answered,
                                     const control::ControllerOutput& out,
                                     std::int64_t solve_time_ns);

}  // namespace amsys::runtime
