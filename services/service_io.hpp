#pragma once
// What the service mains share beyond common/runtime: the participant from the service flags, and
// the clocks the supervisor judges samples by. The nodes and the conversions are in
// common/runtime; a main only wires them to topics.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/refusals.hpp"
#include "amsys/runtime/service_options.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/system.hpp"
#include "amsys/util/time.hpp"

namespace amsys::runtime {

using amsys::kExitFailure;
using amsys::kExitOk;

// This process's monotonic clock in seconds.
inline double wall_s() {
  return static_cast<double>(util::monotonic_ns()) * 1e-9;
}

// A sample's source timestamp (the writer's clock at the write) in seconds.
inline double source_seconds(const transport::SampleInfo& info) {
  return static_cast<double>(info.source_ns) * 1e-9;
}

// Writes `m` with its send_ns stamped now on the wall clock (the loop latency's send stamps,
// docs/architecture.md, "Loop latency"): the last thing before the write.
template <class T>
void write_stamped(transport::Writer<T>& writer, T m) {
  m.send_ns = util::wall_clock_ns();
  writer.write(m);
}

inline std::unique_ptr<transport::Participant> make_participant(const ServiceOptions& o,
                                                                const std::string& name,
                                                                double control_period_s) {
  apply_scheduling(o);
  transport::ParticipantConfig config = transport::make_participant_config(
      o.common.dds, o.common.domain, o.common.dds_interface, name, o.common.dds_peers);
  config.mode = o.lockstep() ? transport::LoopMode::lockstep : transport::LoopMode::realtime;
  config.control_period = std::chrono::nanoseconds(util::nanoseconds(control_period_s));
  // The service's identity is its own name: amsys-plant is "plant" (deploy/security/policy.yaml).
  config.security = transport::security_config(o.common.security, o.common.security_identity,
                                               name.substr(name.find('-') + 1));
  return transport::Participant::create(config);
}

}  // namespace amsys::runtime
