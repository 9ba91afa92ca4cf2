#include "amsys/runtime/estimator_node.hpp"

#include "amsys/model/dynamics.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/plant_node.hpp"

namespace amsys::runtime {

EstimatorNode::EstimatorNode(std::shared_ptr<const control::ControllerDesign> design)
    : design_(std::move(design)), estimator_(design_->estimator_config()) {}

const estimation::StateEstimate& EstimatorNode::on_measurement(std::uint64_t seq,
                                                               const model::Vec8& q_measured) {
  if (!started_) {
    const control::StartState s =
        control::start_state(*design_, q_measured - design_->profile().estimator.measurement_bias);
    tau_applied_ = s.tau;
    estimator_.reset(s.q0, s.tau);
    started_ = true;
  }
  const estimation::StateEstimate& est = estimator_.update(q_measured, tau_applied_);
  q_hat_ring_[seq % kRing] = est.q;
  seq_ring_[seq % kRing] = seq;
  last_seq_ = seq;
  return est;
}

void EstimatorNode::on_command(std::uint64_t measurement_seq, const model::Vec6& u) {
  if (!started_) return;
  const std::size_t slot = measurement_seq % kRing;
  const model::Vec8& q =
      seq_ring_[slot] == measurement_seq ? q_hat_ring_[slot] : q_hat_ring_[last_seq_ % kRing];
  const model::Mat86 b = model::input_matrix(design_->nominal_vehicle(), q);
  tau_applied_.noalias() = b * u;  // as control::Controller: nominal B, what u should produce
  have_command_ = true;
  command_seq_ = measurement_seq;
}

EstimatorService::EstimatorService(std::shared_ptr<const control::ControllerDesign> design,
                                   bool lockstep)
    : design_(design), node_(std::move(design)), lockstep_(lockstep) {}

const msg::StateEstimate* EstimatorService::process(const msg::Measurement& m,
                                                    std::int64_t receive_ns) {
  const estimation::StateEstimate& est = node_.on_measurement(m.seq, to_vector<8>(m.q));
  out_ = estimate_message(published_++, m, est);
  out_.measurement_receive_ns = receive_ns;
  out_.refused_inputs =
      static_cast<std::uint32_t>(bad_measurements_.count() + bad_commands_.count());
  return &out_;
}

const msg::StateEstimate* EstimatorService::on_measurement(const msg::Measurement& m,
                                                           std::int64_t receive_ns) {
  if (!all_finite(m.q)) {
    bad_measurements_.refuse("seq {}: NaN or Inf in q", m.seq);
    return nullptr;
  }
  if (node_.started() && m.seq <= node_.last_seq()) {
    if (back_.old(m.seq)) {
      spdlog::warn(
          "measurements went back from seq {} to {} (a restarted plant, or a foreign sample "
          "numbered ahead): following them (times so far: {})",
          node_.last_seq(), m.seq, back_.times());
      return process(m, receive_ns);
    }
    // A re-sent measurement (lockstep): answer again with the estimate already made.
    ++duplicates_;
    return m.seq == node_.last_seq() ? &out_ : nullptr;
  }
  back_.taken();
  if (lockstep_ && !node_.ready_for(m.seq)) {
    pending_ = m;
    pending_receive_ns_ = receive_ns;
    return nullptr;
  }
  return process(m, receive_ns);
}

const msg::StateEstimate* EstimatorService::on_command(const msg::ActuatorCommand& c) {
  if (!command_valid(design_->nominal_vehicle(), to_vector<6>(c.u))) {
    bad_commands_.refuse("answering measurement {}: NaN, Inf or outside the physical limits",
                         c.measurement_seq);
    return nullptr;
  }
  if (node_.started() && (c.measurement_seq == node_.last_seq() || !lockstep_)) {
    node_.on_command(c.measurement_seq, to_vector<6>(c.u));
  }
  if (pending_ && node_.ready_for(pending_->seq)) {
    const msg::Measurement m = *pending_;
    pending_.reset();
    return process(m, pending_receive_ns_);
  }
  return nullptr;
}

}  // namespace amsys::runtime
