#pragma once
// The estimator service's core: the same estimator, fed the same way, as the one inside
// control::Controller. amsys-sim runs this node too, so the distributed loop in lockstep and the
// simulator run one estimator.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "amsys/control/controller.hpp"
#include "amsys/estimation/estimator.hpp"
#include "amsys/runtime/refusals.hpp"
#include "amsys/runtime/stream_back.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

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

// The estimator service at message level: measurements and the commands that answered them in,
// estimates out. Values that are not finite, or commands the plant would refuse, are refused and
// counted (they must not feed the estimate either). Lockstep: measurement k waits until the
// command answering k - 1 is in, and a re-sent measurement is answered with the estimate already
// made for it.
class EstimatorService {
 public:
  EstimatorService(std::shared_ptr<const control::ControllerDesign> design, bool lockstep);

  // The estimate to publish in answer, or nullptr. `receive_ns`: the measurement's receipt on the
  // wall clock, carried in the estimate for the loop latency (0: not measured); the caller
  // stamps send_ns at the write.
  const msg::StateEstimate* on_measurement(const msg::Measurement& m, std::int64_t receive_ns = 0);
  const msg::StateEstimate* on_command(const msg::ActuatorCommand& c);

  std::uint64_t published() const { return published_; }
  std::uint64_t duplicates() const { return duplicates_; }
  // Times the measurements went back and the new stream was followed (runtime::StreamBack).
  std::uint64_t streams_followed() const { return back_.times(); }
  std::uint64_t refused_measurements() const { return bad_measurements_.count(); }
  std::uint64_t refused_commands() const { return bad_commands_.count(); }

 private:
  const msg::StateEstimate* process(const msg::Measurement& m, std::int64_t receive_ns);

  std::shared_ptr<const control::ControllerDesign> design_;
  EstimatorNode node_;
  bool lockstep_;
  std::optional<msg::Measurement> pending_;
  std::int64_t pending_receive_ns_ = 0;
  msg::StateEstimate out_{};
  std::uint64_t published_ = 0, duplicates_ = 0;
  StreamBack back_;
  RefusalCounter bad_measurements_{"measurement"}, bad_commands_{"actuator command"};
};

}  // namespace amsys::runtime
