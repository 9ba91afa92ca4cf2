#include "amsys/services/estimator_node.hpp"

#include "amsys/model/dynamics.hpp"

namespace amsys::services {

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

}  // namespace amsys::services
