#pragma once
// The estimator service's core: the same estimator, fed the same way, as the one inside
// control::Controller, so that the distributed loop in lockstep reproduces amsys-sim exactly.

#include <array>
#include <cstdint>
#include <memory>

#include "amsys/control/controller.hpp"
#include "amsys/estimation/estimator.hpp"

namespace amsys::services {

class EstimatorNode {
 public:
  explicit EstimatorNode(std::shared_ptr<const control::ControllerDesign> design);

  // Measurement `seq`; the first one starts the estimator at rest there (bumpless, as the
  // controller does).
  const estimation::StateEstimate& on_measurement(std::uint64_t seq, const model::Vec8& q_measured);
  // The command that answered measurement `measurement_seq`: the generalized force it produces
  // with the nominal B at that step's estimate feeds the next update.
  void on_command(std::uint64_t measurement_seq, const model::Vec6& u);

  bool started() const { return started_; }
  // Lockstep: measurement `seq` may be processed once the command answering seq - 1 is in.
  bool ready_for(std::uint64_t seq) const {
    return !started_ || (have_command_ && command_seq_ + 1 >= seq);
  }
  std::uint64_t last_seq() const { return last_seq_; }

 private:
  std::shared_ptr<const control::ControllerDesign> design_;
  estimation::Estimator estimator_;
  static constexpr std::size_t kRing = 64;
  std::array<model::Vec8, kRing> q_hat_ring_{};  // estimate per seq % kRing
  std::array<std::uint64_t, kRing> seq_ring_{};
  model::Vec8 tau_applied_ = model::Vec8::Zero();
  bool started_ = false;
  bool have_command_ = false;
  std::uint64_t command_seq_ = 0;
  std::uint64_t last_seq_ = 0;
};

}  // namespace amsys::services
