#include "amsys/runtime/controller_node.hpp"

#include "amsys/util/system.hpp"
#include "amsys/util/time.hpp"

namespace amsys::runtime {

ControllerService::ControllerService(std::shared_ptr<const control::ControllerDesign> design,
                                     std::uint32_t plans_needed, int status_every)
    : controller_(std::move(design)),
      plans_needed_(plans_needed),
      status_every_(static_cast<std::uint64_t>(std::max(1, status_every))) {}

ControllerService::Answer ControllerService::on_estimate(const msg::StateEstimate& e,
                                                         std::int64_t receive_ns) {
  if (!all_finite(e.q) || !all_finite(e.qd) || !all_finite(e.q_measured)) {
    bad_estimates_.refuse("answering measurement {}: NaN or Inf", e.measurement_seq);
    return {};
  }
  if (!plan_complete()) {
    ++skipped_;
    return {};
  }
  if (answered_any_ && e.measurement_seq <= cmd_.measurement_seq) {
    if (!back_.old(e.measurement_seq)) {
      // A re-sent estimate (lockstep): the plant did not get the answer; send it again.
      return {e.measurement_seq == cmd_.measurement_seq ? &cmd_ : nullptr, nullptr};
    }
    spdlog::warn(
        "estimates went back from measurement {} to {} (a restarted plant or estimator, or a "
        "foreign sample numbered ahead): following them (times so far: {})",
        cmd_.measurement_seq, e.measurement_seq, back_.times());
  } else {
    back_.taken();
  }
  const std::int64_t t0 = util::monotonic_ns();
  const double t = util::plant_seconds(e.stamp_ns);
  reference_ = plan_.trajectory().sample(t);
  const control::ControllerInput in =
      control::make_input(t, e.measurement_seq, to_vector<8>(e.q_measured), reference_);
  estimation::StateEstimate est;
  est.q = to_vector<8>(e.q);
  est.qd = to_vector<8>(e.qd);
  const control::ControllerOutput& out = controller_.step(in, est);
  cmd_ = command_message(steps_, e, out);
  cmd_.estimate_receive_ns = receive_ns;
  cmd_.refused_inputs = static_cast<std::uint32_t>(bad_estimates_.count() + plan_.plans_dropped());
  answered_any_ = true;
  Answer a{&cmd_, nullptr};
  if (steps_ % status_every_ == 0) {
    status_ = status_message(steps_, e, out, util::monotonic_ns() - t0);
    a.status = &status_;
  }
  ++steps_;
  return a;
}

}  // namespace amsys::runtime
