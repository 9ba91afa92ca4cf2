#pragma once
// The controller service at message level: trajectory segments and state estimates in, actuator
// commands and controller status out. The control law is control::Controller, one include away;
// this node adds what the service does around it: it takes the plan as the planner publishes it
// (PlanAssembler), refuses estimates that are not finite, answers a re-sent estimate with the
// command already made, and (lockstep) waits for the whole plan before the first answer.

#include <cstdint>
#include <memory>

#include "amsys/control/controller.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/refusals.hpp"
#include "amsys/runtime/stream_back.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

class ControllerService {
 public:
  // `plans_needed`: no answer before this many plans are in (the planner's first plan is the hold
  // at the start, then one per goal): in lockstep, 1 + the scenario's goals, so that the run does
  // not depend on when the plans arrive. `status_every`: a status every N answers.
  ControllerService(std::shared_ptr<const control::ControllerDesign> design,
                    std::uint32_t plans_needed = 1, int status_every = 1);

  // True when the segment completed a newer plan, now in use.
  bool on_segment(const msg::TrajectorySegment& s) { return plan_.add(s); }

  struct Answer {
    const msg::ActuatorCommand* command = nullptr;  // nullptr: nothing to publish
    const msg::ControllerStatus* status = nullptr;
  };
  // `receive_ns`: the estimate's receipt on the wall clock, carried in the command for the loop
  // latency (0: not measured); the caller stamps send_ns at the write.
  Answer on_estimate(const msg::StateEstimate& e, std::int64_t receive_ns = 0);

  const control::Controller& controller() const { return controller_; }
  const control::ControllerOutput& output() const { return controller_.output(); }
  // The reference the last answer tracked: the plan sampled at its measurement's time.
  const planning::ZetaReference& reference() const { return reference_; }
  const PlanAssembler& plan() const { return plan_; }
  bool plan_complete() const { return plan_.plan_id() >= plans_needed_; }
  std::uint64_t steps() const { return steps_; }
  std::uint64_t skipped_before_plan() const { return skipped_; }
  std::uint64_t refused_estimates() const { return bad_estimates_.count(); }
  // Times the estimates' measurements went back and the new stream was followed.
  std::uint64_t streams_followed() const { return back_.times(); }

 private:
  control::Controller controller_;
  PlanAssembler plan_;
  std::uint32_t plans_needed_;
  std::uint64_t status_every_;
  planning::ZetaReference reference_;
  msg::ActuatorCommand cmd_{};
  msg::ControllerStatus status_{};
  bool answered_any_ = false;
  std::uint64_t steps_ = 0, skipped_ = 0;
  StreamBack back_;
  RefusalCounter bad_estimates_{"state estimate"};
};

}  // namespace amsys::runtime
