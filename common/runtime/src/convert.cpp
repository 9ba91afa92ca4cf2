#include "amsys/runtime/convert.hpp"

#include <stdexcept>

#include "amsys/model/kinematics.hpp"
#include "amsys/util/time.hpp"

namespace amsys::runtime {

msg::F64x9 rotation_to_array(const Eigen::Matrix3d& r) {
  msg::F64x9 a{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[static_cast<std::size_t>(3 * i + j)] = r(i, j);
  return a;
}

Eigen::Matrix3d rotation_from_array(const msg::F64x9& a) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = a[static_cast<std::size_t>(3 * i + j)];
  return r;
}

std::string_view failsafe_name(msg::FailsafeState s) {
  switch (s) {
    case msg::FailsafeState::normal:
      return "normal";
    case msg::FailsafeState::holding:
      return "holding";
    case msg::FailsafeState::safe_descent:
      return "safe descent";
  }
  return "unknown";
}

std::string_view health_name(msg::HealthState s) {
  switch (s) {
    case msg::HealthState::ok:
      return "ok";
    case msg::HealthState::degraded:
      return "degraded";
    case msg::HealthState::lost:
      return "lost";
  }
  return "unknown";
}

std::string_view service_name(msg::ServiceId s) {
  switch (s) {
    case msg::ServiceId::plant:
      return "plant";
    case msg::ServiceId::estimator:
      return "estimator";
    case msg::ServiceId::planner:
      return "planner";
    case msg::ServiceId::controller:
      return "controller";
    case msg::ServiceId::supervisor:
      return "supervisor";
  }
  return "unknown";
}

namespace {

msg::TaskGoal goal_message(const planning::TaskGoal& g, std::uint32_t goal_id) {
  msg::TaskGoal m{};
  m.goal_id = goal_id;
  m.start_ns = util::nanoseconds(g.start_s);
  m.duration_ns = util::nanoseconds(g.duration_s);
  m.position = to_array<3>(g.pose.position);
  m.rotation = rotation_to_array(g.pose.rotation);
  return m;
}

msg::FaultCommand fault_message(const planning::ScenarioEvent& e) {
  msg::FaultCommand f{};
  f.at_ns = util::nanoseconds(e.time_s);
  if (e.type == planning::EventType::kFault) {
    f.action = static_cast<std::uint8_t>(msg::FaultAction::inject);
    f.actuator = static_cast<std::uint8_t>(e.fault.actuator);
    f.loss = e.fault.loss;
    f.drag_ratio_gain = e.fault.drag_ratio_gain;
    f.ramp_ns = util::nanoseconds(e.fault.ramp_s);
    f.duration_ns = std::isfinite(e.fault.duration_s) ? util::nanoseconds(e.fault.duration_s) : 0;
  } else {
    const msg::FaultAction a =
        e.clear_actuator < 0 ? msg::FaultAction::clear_all : msg::FaultAction::clear;
    f.action = static_cast<std::uint8_t>(a);
    f.actuator = static_cast<std::uint8_t>(std::max(0, e.clear_actuator));
  }
  return f;
}

msg::PayloadEvent payload_message(const planning::ScenarioEvent& e) {
  msg::PayloadEvent p{};
  const bool attach = e.type == planning::EventType::kPayloadAttach;
  p.action =
      static_cast<std::uint8_t>(attach ? msg::PayloadAction::attach : msg::PayloadAction::release);
  p.mass_kg = e.payload_kg;
  p.at_ns = util::nanoseconds(e.time_s);
  return p;
}

}  // namespace

Schedule scenario_schedule(const planning::Scenario& sc, bool with_faults, bool with_payload) {
  Schedule s;
  std::uint32_t id = 1000;
  std::uint64_t seq = 0;
  for (std::size_t i = 0; i < sc.goals.size(); ++i) {
    s.goals.push_back(goal_message(sc.goals[i], static_cast<std::uint32_t>(i + 1)));
    s.goals.back().seq = seq++;
  }
  for (const planning::ScenarioEvent& e : sc.events) {
    switch (e.type) {
      case planning::EventType::kPayloadAttach:
      case planning::EventType::kPayloadRelease:
        if (!with_payload) break;
        s.payloads.push_back(payload_message(e));
        s.payloads.back().seq = seq++;
        s.payloads.back().command_id = ++id;
        break;
      case planning::EventType::kFault:
      case planning::EventType::kFaultClear:
        if (!with_faults) break;
        s.faults.push_back(fault_message(e));
        s.faults.back().seq = seq++;
        s.faults.back().command_id = ++id;
        break;
    }
  }
  return s;
}

planning::TaskGoal goal_from_message(const msg::TaskGoal& m, double now_s) {
  planning::TaskGoal g;
  g.start_s = m.start_ns < 0 ? now_s + 0.5 : util::seconds(m.start_ns);
  g.duration_s = util::seconds(m.duration_ns);
  g.pose.position = to_vector<3>(m.position);
  g.pose.rotation = rotation_from_array(m.rotation);
  return g;
}

void fill_segment(msg::TrajectorySegment& out, const planning::TrajectorySegment& s) {
  out.t0_ns = util::nanoseconds(s.t0_s);
  out.duration_ns = util::nanoseconds(s.duration_s);
  out.p0 = to_array<6>(s.p0);
  out.v0 = to_array<6>(s.v0);
  out.a0 = to_array<6>(s.a0);
  out.pf = to_array<6>(s.pf);
  out.vf = to_array<6>(s.vf);
  out.af = to_array<6>(s.af);
}

planning::TrajectorySegment segment_from_message(const msg::TrajectorySegment& m) {
  planning::TrajectorySegment s;
  s.t0_s = util::seconds(m.t0_ns);
  s.duration_s = util::seconds(m.duration_ns);
  s.p0 = to_vector<6>(m.p0);
  s.v0 = to_vector<6>(m.v0);
  s.a0 = to_vector<6>(m.a0);
  s.pf = to_vector<6>(m.pf);
  s.vf = to_vector<6>(m.vf);
  s.af = to_vector<6>(m.af);
  return s;
}

std::vector<msg::TrajectorySegment> plan_messages(const planning::Trajectory& trajectory,
                                                  std::uint32_t plan_id, std::uint64_t& seq,
                                                  std::int64_t stamp_ns) {
  const auto& segments = trajectory.segments();
  std::vector<msg::TrajectorySegment> out(segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    msg::TrajectorySegment& m = out[i];
    m.seq = seq++;
    m.stamp_ns = stamp_ns;
    m.segment_id = static_cast<std::uint32_t>(i);
    m.segment_count = static_cast<std::uint32_t>(segments.size());
    m.plan_id = plan_id;
    fill_segment(m, segments[i]);
  }
  return out;
}

bool PlanAssembler::add(const msg::TrajectorySegment& m) {
  ++received_;
  if (m.plan_id <= plan_id_) return false;
  if (m.segment_count == 0 || m.segment_id >= m.segment_count) {
    ++dropped_;  // a plan of no segment, or a segment outside its plan: no plan at all
    return false;
  }
  auto& plan = partial_[m.plan_id];
  plan[m.segment_id] = m;
  if (plan.size() < m.segment_count) return false;
  planning::Trajectory t;
  try {
    for (const auto& [id, s] : plan) t.add(segment_from_message(s));
  } catch (const std::invalid_argument&) {
    ++dropped_;
    partial_.erase(m.plan_id);
    return false;
  }
  trajectory_ = std::move(t);
  plan_id_ = m.plan_id;
  partial_.erase(partial_.begin(), partial_.upper_bound(plan_id_));
  return true;
}

model::FaultSpec fault_spec(const msg::FaultCommand& c, double now_s) {
  model::FaultSpec spec;
  spec.actuator = static_cast<model::Actuator>(c.actuator);
  spec.loss = c.loss;
  spec.drag_ratio_gain = c.drag_ratio_gain;
  spec.start_s = c.at_ns < 0 ? now_s : util::seconds(c.at_ns);
  spec.ramp_s = util::seconds(c.ramp_ns);
  spec.duration_s = util::seconds(c.duration_ns);
  return spec;
}

msg::Measurement measurement_message(const model::PlantSample& y) {
  return msg::Measurement{y.seq, y.stamp_ns, to_array<8>(y.q_measured)};
}

msg::Truth truth_message(const model::VehicleParams& vehicle, const model::PlantSample& y) {
  msg::Truth t{};
  t.seq = y.seq;
  t.stamp_ns = y.stamp_ns;
  t.q = to_array<8>(y.q_true);
  t.qd = to_array<8>(y.qd_true);
  const model::Pose ee = model::end_effector_pose(vehicle, y.q_true);
  t.ee_position = to_array<3>(ee.position);
  t.ee_rotation = rotation_to_array(ee.rotation);
  t.u_applied = to_array<6>(y.u_clipped);
  return t;
}

msg::StateEstimate estimate_message(std::uint64_t seq, const msg::Measurement& answered,
                                    const estimation::StateEstimate& estimate) {
  msg::StateEstimate m{};
  m.seq = seq;
  m.stamp_ns = answered.stamp_ns;
  m.measurement_seq = answered.seq;
  m.q = to_array<8>(estimate.q);
  m.qd = to_array<8>(estimate.qd);
  m.q_measured = answered.q;
  m.measurement_send_ns = answered.send_ns;  // the caller stamps the receipt and the send
  return m;
}

msg::ActuatorCommand command_message(std::uint64_t seq, const msg::StateEstimate& answered,
                                     const control::ControllerOutput& out) {
  msg::ActuatorCommand c{};
  c.seq = seq;
  c.stamp_ns = answered.stamp_ns;
  c.measurement_seq = answered.measurement_seq;
  c.u = to_array<6>(out.u);
  c.estimate_seq = answered.seq;
  c.measurement_send_ns = answered.measurement_send_ns;  // the caller stamps the receipt and send
  c.measurement_receive_ns = answered.measurement_receive_ns;
  c.estimate_send_ns = answered.send_ns;
  return c;
}

msg::ControllerStatus status_message(std::uint64_t seq, const msg::StateEstimate& answered,
                                     const control::ControllerOutput& out,
                                     std::int64_t solve_time_ns) {
  msg::ControllerStatus s{};
  s.seq = seq;
  s.stamp_ns = answered.stamp_ns;
  s.measurement_seq = answered.measurement_seq;
  s.tau_dis = to_array<8>(out.tau_dis_hat);
  s.qdd_des = to_array<8>(out.qdd_des);
  s.attitude_ref = msg::F64x2{out.theta_ref, out.phi_ref};
  s.tau_des = to_array<8>(out.tau_des);
  s.u_unclipped = to_array<6>(out.u_unclipped);
  s.active_constraints = static_cast<std::uint32_t>(out.active_constraints);
  s.qp_iterations = static_cast<std::uint32_t>(out.qp_iterations);
  s.guard_clips = static_cast<std::uint32_t>(out.clip_count);
  s.solve_time_ns = solve_time_ns;
  s.heading_authority = out.heading_authority;
  return s;
}

}  // namespace amsys::runtime
