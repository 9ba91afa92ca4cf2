#include "amsys/record/sim_layout.hpp"

#include <cmath>
#include <limits>

#include "amsys/model/kinematics.hpp"
#include "amsys/planning/kinematics.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/planner_node.hpp"
#include "amsys/transport/topics.hpp"
#include "amsys/util/system.hpp"
#include "amsys/util/time.hpp"

namespace amsys::record {

namespace {

// Steps held while their parts come in. The plant paces the loop on truth and measurements only
// (every transport::kLockstepAckEvery steps), and a reliable writer keeps the last
// transport::kLockstepHistoryDepth samples: a part of another topic can lag that far behind
// the paced steps and still come, so the ring holds both. A step that runs out of room leaves
// with the part before (a two-host lockstep run with 4096 slots carried 14658 commands).
constexpr std::size_t kSlots = 8192;
static_assert(kSlots >= static_cast<std::size_t>(transport::kLockstepAckEvery) +
                            static_cast<std::size_t>(transport::kLockstepHistoryDepth),
              "the recorder's ring must outlast the pacing and the writers' history together");
// A best-effort status, or the truth of the next step, is given up on after this many newer
// commands or steps.
constexpr std::uint64_t kPartLag = 50;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

template <int N, class A>
Eigen::Matrix<double, N, 1> vec(const A& a) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = static_cast<double>(a[static_cast<std::size_t>(i)]);
  return v;
}

// A part the step has becomes the one carried; a missing one keeps the step before's (counted).
template <class T>
void take_or_carry(bool has, const T& part, std::optional<T>& last, std::uint64_t& carried) {
  if (has) {
    last = part;
  } else {
    ++carried;
  }
}

void fill_truth(const msg::Truth& tr, sim::StepRecord& r) {
  r.t_s = util::plant_seconds(tr.stamp_ns);
  r.q = vec<8>(tr.q);
  r.qd = vec<8>(tr.qd);
  r.ee_position = vec<3>(tr.ee_position);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      r.ee_rotation(i, j) = tr.ee_rotation[static_cast<std::size_t>(3 * i + j)];
  }
}

void fill_fault_state(const msg::PlantFaultState& fs, sim::StepRecord& r) {
  r.payload_kg = fs.payload_attached ? fs.payload_mass_kg : 0.0;
  for (int j = 0; j < 4; ++j) {
    r.actuator_efficiency[j] = fs.thrust_efficiency[static_cast<std::size_t>(j)];
    r.drag_ratio_gain[j] = fs.drag_ratio_gain[static_cast<std::size_t>(j)];
  }
  r.actuator_efficiency[4] = fs.torque_efficiency[0];
  r.actuator_efficiency[5] = fs.torque_efficiency[1];
  r.plant_clip_count = fs.clip_count;
}

}  // namespace

nlohmann::json SimLayoutCounts::to_json() const {
  return {{"steps", steps},
          {"steps_before_first_answer", before_first_answer},
          {"steps_without_truth", without_truth},
          {"late_samples", late},
          {"repeated_samples", repeats},
          {"steps_with_the_part_before",
           {{"measurement", carried_measurement},
            {"estimate", carried_estimate},
            {"command", carried_command},
            {"controller_status", carried_status}}},
          {"trajectory_segments", trajectory_segments}};
}

SimLayoutWriter::SimLayoutWriter(SimLayoutOptions options)
    : options_(std::move(options)), slots_(kSlots) {
  files_ = std::make_unique<sim::SignalRecorder>(options_.dir, options_.decimation);
  if (options_.scenario) {
    metrics_ = std::make_unique<sim::MetricsAccumulator>(*options_.scenario, options_.u_min,
                                                         options_.u_max);
    // As planning::Planner starts: hold the initial ζ from t = 0.
    plan_ = runtime::PlanAssembler(planning::Trajectory(
        planning::TrajectorySegment::hold(0.0, options_.scenario->initial_zeta)));
  }
}

SimLayoutWriter::~SimLayoutWriter() {
  try {
    finish({}, 0.0);
  } catch (...) {
    // finish() explicitly to see errors
  }
}

void SimLayoutWriter::note_seq(std::uint64_t seq) {
  if (seq > newest_) newest_ = seq;
}

SimLayoutWriter::Slot* SimLayoutWriter::slot_for(std::uint64_t seq, bool Slot::*part) {
  if (!next_) next_ = seq;
  // Before the first step has left, a step older than the first one seen may still start the
  // run (topics are not ordered with each other).
  const bool started = counts_.steps + counts_.before_first_answer + counts_.without_truth > 0;
  if (seq < *next_ && !started && newest_ < seq + slots_.size()) next_ = seq;
  if (seq < *next_) {
    // A written step keeps its flags in its slot until the slot is taken by a later step.
    const Slot& written = slots_[seq % slots_.size()];
    if (written.seq == seq && written.*part) {
      ++counts_.repeats;
    } else {
      ++counts_.late;
    }
    return nullptr;
  }
  if (seq >= *next_ + slots_.size()) {
    // No room: the oldest steps leave with what they have; past the newest nothing is pending.
    while (*next_ <= newest_ && seq >= *next_ + slots_.size()) emit_next();
    if (seq >= *next_ + slots_.size()) next_ = seq - slots_.size() + 1;
  }
  Slot& s = slots_[seq % slots_.size()];
  if (!s.used || s.seq != seq) {
    s = Slot{};
    s.used = true;
    s.seq = seq;
  }
  note_seq(seq);
  return &s;
}

void SimLayoutWriter::on(const msg::Truth& m) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  last_truth_ns_ = util::monotonic_ns();
  if (first_truth_ns_ < 0) first_truth_ns_ = last_truth_ns_;
  if (Slot* s = slot_for(m.seq, &Slot::has_truth)) {
    s->truth = m;
    s->has_truth = true;
  }
  drain(false);
}

void SimLayoutWriter::on(const msg::Measurement& m) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  if (Slot* s = slot_for(m.seq, &Slot::has_measurement)) {
    s->measurement = m;
    s->has_measurement = true;
  }
  drain(false);
}

void SimLayoutWriter::on(const msg::StateEstimate& m) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  if (Slot* s = slot_for(m.measurement_seq, &Slot::has_estimate)) {
    s->estimate = m;
    s->has_estimate = true;
  }
  drain(false);
}

void SimLayoutWriter::on(const msg::ActuatorCommand& m) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  if (m.measurement_seq > newest_command_) newest_command_ = m.measurement_seq;
  if (Slot* s = slot_for(m.measurement_seq, &Slot::has_command)) {
    s->command = m;
    s->has_command = true;
  }
  drain(false);
}

void SimLayoutWriter::on(const msg::ControllerStatus& m) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  if (Slot* s = slot_for(m.measurement_seq, &Slot::has_status)) {
    s->status = m;
    s->has_status = true;
  }
  drain(false);
}

void SimLayoutWriter::on(const msg::PlantFaultState& m) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  if (!fault_states_.empty() && m.stamp_ns < fault_states_.back().stamp_ns) {
    fault_states_.clear();  // a restarted plant: its time begins again
  }
  fault_states_.push_back(m);
}

void SimLayoutWriter::on(const msg::TrajectorySegment& m) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  ++counts_.trajectory_segments;
  plan_.add(m);  // as the controller takes plans (runtime::PlanAssembler)
}

bool SimLayoutWriter::ready(std::uint64_t k) const {
  const Slot& s = slots_[k % slots_.size()];
  if (!s.used || s.seq != k) return false;
  if (!(s.has_truth && s.has_measurement && s.has_estimate && s.has_command)) return false;
  if (!s.has_status && (options_.status_every_step || newest_command_ < k + kPartLag)) return false;
  const Slot& n = slots_[(k + 1) % slots_.size()];
  const bool next_truth = n.used && n.seq == k + 1 && n.has_truth;
  return next_truth || newest_ >= k + kPartLag;
}

void SimLayoutWriter::drain(bool all) {
  while (next_ && *next_ <= newest_) {
    const std::uint64_t k = *next_;
    if (!(all || ready(k) || newest_ >= k + options_.max_wait_steps)) break;
    emit_next();
  }
}

void SimLayoutWriter::emit_next() {
  const std::uint64_t k = *next_;
  Slot& s = slots_[k % slots_.size()];
  const bool present = s.used && s.seq == k;
  if (present && has_every_part(s)) {
    write_step(k, s);
  } else if (present && s.has_truth) {
    ++counts_.before_first_answer;  // a part the loop has not made once yet
  } else {
    ++counts_.without_truth;
  }
  if (present) s.used = false;
  ++*next_;
}

bool SimLayoutWriter::has_every_part(const Slot& s) const {
  return s.has_truth && (s.has_measurement || last_measurement_) &&
         (s.has_estimate || last_estimate_) && (s.has_command || last_command_);
}

void SimLayoutWriter::take_parts(const Slot& s) {
  take_or_carry(s.has_measurement, s.measurement, last_measurement_, counts_.carried_measurement);
  take_or_carry(s.has_estimate, s.estimate, last_estimate_, counts_.carried_estimate);
  take_or_carry(s.has_command, s.command, last_command_, counts_.carried_command);
  take_or_carry(s.has_status, s.status, last_status_, counts_.carried_status);
}

void SimLayoutWriter::write_step(std::uint64_t k, const Slot& s) {
  take_parts(s);
  sim::StepRecord& r = record_;
  r.seq = k;
  fill_truth(s.truth, r);
  fill_fault_state(fault_state_at(s.truth.stamp_ns), r);
  r.q_measured = vec<8>(last_measurement_->q);
  r.q_hat = vec<8>(last_estimate_->q);
  r.qd_hat = vec<8>(last_estimate_->qd);
  fill_reference(r);
  r.u = vec<6>(last_command_->u);
  fill_controller_status(s.has_status, r);
  r.plant_clipped = plant_clipped(k, *last_command_);

  files_->record(r);
  if (metrics_ && !metrics_stopped_) metrics_stopped_ = !metrics_->add(r);
  ++counts_.steps;
}

msg::PlantFaultState SimLayoutWriter::fault_state_at(std::int64_t stamp_ns) {
  while (fault_states_.size() >= 2 && fault_states_[1].stamp_ns <= stamp_ns) {
    fault_states_.pop_front();
  }
  if (!fault_states_.empty() && fault_states_.front().stamp_ns <= stamp_ns) {
    return fault_states_.front();
  }
  msg::PlantFaultState nominal{};
  nominal.thrust_efficiency = {1.0, 1.0, 1.0, 1.0};
  nominal.drag_ratio_gain = {1.0, 1.0, 1.0, 1.0};
  nominal.torque_efficiency = {1.0, 1.0};
  return nominal;
}

void SimLayoutWriter::fill_reference(sim::StepRecord& r) const {
  if (plan_.trajectory().empty()) {
    r.reference.position.setConstant(kNan);
    r.reference.velocity.setConstant(kNan);
    r.reference.acceleration.setConstant(kNan);
  } else {
    r.reference = plan_.trajectory().sample(r.t_s);
  }
  const model::Pose ee_ref =
      model::end_effector_pose(options_.vehicle, runtime::q_of_zeta(r.reference.position));
  r.ee_ref_position = ee_ref.position;
  r.ee_ref_rotation = ee_ref.rotation;
  r.ee_position_error_m = (r.ee_position - ee_ref.position).norm();
  r.ee_orientation_error_rad = planning::rotation_angle_between(r.ee_rotation, ee_ref.rotation);
}

void SimLayoutWriter::fill_controller_status(bool fresh_status, sim::StepRecord& r) {
  if (!last_status_) {
    r.theta_ref = r.phi_ref = kNan;
    r.u_unclipped.setConstant(kNan);
    r.tau_des.setConstant(kNan);
    r.tau_dis_hat.setConstant(kNan);
    r.qdd_des.setConstant(kNan);
    r.active_constraints = 0;
    r.qp_iterations = 0;
    r.guard_clipped = false;
    r.guard_clip_count = 0;
    return;
  }
  const msg::ControllerStatus& st = *last_status_;
  r.u_unclipped = vec<6>(st.u_unclipped);
  r.tau_des = vec<8>(st.tau_des);
  r.theta_ref = st.attitude_ref[0];
  r.phi_ref = st.attitude_ref[1];
  r.tau_dis_hat = vec<8>(st.tau_dis);
  r.qdd_des = vec<8>(st.qdd_des);
  r.active_constraints = static_cast<int>(st.active_constraints);
  r.qp_iterations = static_cast<int>(st.qp_iterations);
  r.guard_clipped = fresh_status && st.guard_clips > last_guard_clips_;
  r.guard_clip_count = st.guard_clips;
  last_guard_clips_ = st.guard_clips;
}

bool SimLayoutWriter::plant_clipped(std::uint64_t k, const msg::ActuatorCommand& cmd) const {
  // The plant's next truth carries command k after its clipping to the physical limits.
  const Slot& n = slots_[(k + 1) % slots_.size()];
  if (!(n.used && n.seq == k + 1 && n.has_truth)) return false;
  bool clipped = false;
  for (std::size_t i = 0; i < 6; ++i) clipped |= n.truth.u_applied[i] != cmd.u[i];
  return clipped;
}

void SimLayoutWriter::finish(nlohmann::json run, double wall_time_s) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  drain(true);
  files_->close();
  if (metrics_) {
    const bool stepped = last_truth_ns_ > first_truth_ns_ && first_truth_ns_ >= 0;
    const sim::Metrics m = metrics_->finish(
        stepped ? 1e-9 * static_cast<double>(last_truth_ns_ - first_truth_ns_) : wall_time_s);
    run["recorder"] = counts_.to_json();
    sim::write_metrics_json(options_.dir, m, run);
  }
}

SimLayoutCounts SimLayoutWriter::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

}  // namespace amsys::record
