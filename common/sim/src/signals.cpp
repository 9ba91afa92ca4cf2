#include "amsys/sim/signals.hpp"

#include <Eigen/Geometry>
#include <filesystem>
#include <stdexcept>

namespace amsys::sim {

namespace {

const std::array<const char*, 8> kQ = {"x", "y", "z", "psi", "theta", "phi", "theta1", "theta2"};
const std::array<bool, 8> kQAngle = {false, false, false, true, true, true, true, true};
const std::array<const char*, 6> kZeta = {"x", "y", "z", "psi", "theta1", "theta2"};
const std::array<bool, 6> kZetaAngle = {false, false, false, true, true, true};
const std::array<const char*, 6> kU = {"F1", "F2", "F3", "F4", "tau1", "tau2"};
const std::array<const char*, 6> kUUnit = {"[N]", "[N]", "[N]", "[N]", "[Nm]", "[Nm]"};
const std::array<const char*, 6> kActuator = {"rotor1", "rotor2", "rotor3",
                                              "rotor4", "joint1", "joint2"};

std::string unit(bool angle, int derivative) {
  static const char* lin[] = {"[m]", "[m/s]", "[m/s^2]"};
  static const char* ang[] = {"[rad]", "[rad/s]", "[rad/s^2]"};
  return angle ? ang[derivative] : lin[derivative];
}

void q_columns(std::vector<std::string>& c, const std::string& suffix, int derivative) {
  const std::string d = derivative == 1 ? "d" : (derivative == 2 ? "dd" : "");
  for (int i = 0; i < 8; ++i)
    c.push_back(std::string(kQ[i]) + d + suffix + unit(kQAngle[i], derivative));
}

void zeta_columns(std::vector<std::string>& c, const std::string& suffix, int derivative) {
  const std::string d = derivative == 1 ? "d" : (derivative == 2 ? "dd" : "");
  for (int i = 0; i < 6; ++i) {
    c.push_back(std::string(kZeta[i]) + d + suffix + unit(kZetaAngle[i], derivative));
  }
}

void force_columns(std::vector<std::string>& c, const std::string& prefix, bool acceleration) {
  for (int i = 0; i < 8; ++i) {
    const char* u =
        acceleration ? (kQAngle[i] ? "[rad/s^2]" : "[m/s^2]") : (kQAngle[i] ? "[Nm]" : "[N]");
    c.push_back(prefix + kQ[i] + u);
  }
}

void pose_columns(std::vector<std::string>& c, const std::string& suffix) {
  for (const char* n : {"ee_x", "ee_y", "ee_z"}) c.push_back(std::string(n) + suffix + "[m]");
  for (const char* n : {"ee_qw", "ee_qx", "ee_qy", "ee_qz"})
    c.push_back(std::string(n) + suffix + "[-]");
}

void add_pose(util::CsvWriter& w, const Vec3& p, const Mat3& r) {
  Eigen::Quaterniond q(r);
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign, so the columns are continuous
  w.add_all(p);
  w.add(q.w()).add(q.x()).add(q.y()).add(q.z());
}

}  // namespace

std::string group_file_name(SignalGroup group) {
  switch (group) {
    case SignalGroup::kTruth:
      return "truth.csv";
    case SignalGroup::kMeasurement:
      return "measurement.csv";
    case SignalGroup::kEstimate:
      return "estimate.csv";
    case SignalGroup::kReference:
      return "reference.csv";
    case SignalGroup::kCommand:
      return "command.csv";
    case SignalGroup::kDob:
      return "dob.csv";
    case SignalGroup::kFaults:
      return "faults.csv";
    case SignalGroup::kConstraints:
      return "constraints.csv";
  }
  return "unknown.csv";
}

std::vector<std::string> group_columns(SignalGroup group) {
  std::vector<std::string> c = {"seq", "t[s]"};
  switch (group) {
    case SignalGroup::kTruth:
      q_columns(c, "", 0);
      q_columns(c, "", 1);
      pose_columns(c, "");
      c.push_back("payload[kg]");
      break;
    case SignalGroup::kMeasurement:
      q_columns(c, "", 0);
      break;
    case SignalGroup::kEstimate:
      q_columns(c, "", 0);
      q_columns(c, "", 1);
      break;
    case SignalGroup::kReference:
      zeta_columns(c, "_r", 0);
      zeta_columns(c, "_r", 1);
      zeta_columns(c, "_r", 2);
      c.push_back("theta_r[rad]");
      c.push_back("phi_r[rad]");
      pose_columns(c, "_r");
      c.push_back("ee_err[m]");
      c.push_back("ee_rot_err[rad]");
      break;
    case SignalGroup::kCommand:
      for (int i = 0; i < 6; ++i) c.push_back(std::string(kU[i]) + kUUnit[i]);
      for (int i = 0; i < 6; ++i) c.push_back(std::string(kU[i]) + "_mix" + kUUnit[i]);
      c.push_back("clipped[-]");
      break;
    case SignalGroup::kDob:
      force_columns(c, "tau_dis_", false);
      force_columns(c, "qdd_des_", true);
      force_columns(c, "tau_des_", false);
      break;
    case SignalGroup::kFaults:
      for (const char* a : kActuator) c.push_back(std::string("eff_") + a + "[-]");
      for (int i = 0; i < 4; ++i) c.push_back("drag_gain_" + std::string(kActuator[i]) + "[-]");
      c.push_back("payload[kg]");
      break;
    case SignalGroup::kConstraints:
      for (const char* n : {"active[-]", "qp_iterations[-]", "guard_clip[-]", "plant_clip[-]",
                            "guard_clips_total[-]", "plant_clips_total[-]"}) {
        c.push_back(n);
      }
      break;
  }
  return c;
}

void write_group_row(util::CsvWriter& w, SignalGroup group, const StepRecord& r) {
  w.add(r.seq).add(r.t_s);
  switch (group) {
    case SignalGroup::kTruth:
      w.add_all(r.q).add_all(r.qd);
      add_pose(w, r.ee_position, r.ee_rotation);
      w.add(r.payload_kg);
      break;
    case SignalGroup::kMeasurement:
      w.add_all(r.q_measured);
      break;
    case SignalGroup::kEstimate:
      w.add_all(r.q_hat).add_all(r.qd_hat);
      break;
    case SignalGroup::kReference:
      w.add_all(r.reference.position)
          .add_all(r.reference.velocity)
          .add_all(r.reference.acceleration);
      w.add(r.theta_ref).add(r.phi_ref);
      add_pose(w, r.ee_ref_position, r.ee_ref_rotation);
      w.add(r.ee_position_error_m).add(r.ee_orientation_error_rad);
      break;
    case SignalGroup::kCommand:
      w.add_all(r.u).add_all(r.u_unclipped).add(r.guard_clipped);
      break;
    case SignalGroup::kDob:
      w.add_all(r.tau_dis_hat).add_all(r.qdd_des).add_all(r.tau_des);
      break;
    case SignalGroup::kFaults:
      w.add_all(r.actuator_efficiency).add_all(r.drag_ratio_gain).add(r.payload_kg);
      break;
    case SignalGroup::kConstraints:
      w.add(r.active_constraints).add(r.qp_iterations).add(r.guard_clipped).add(r.plant_clipped);
      w.add(r.guard_clip_count).add(r.plant_clip_count);
      break;
  }
  w.end_row();
}

SignalRecorder::SignalRecorder(const std::string& dir, int decimation)
    : decimation_(decimation < 1 ? 1 : decimation) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
  for (std::size_t i = 0; i < kAllSignalGroups.size(); ++i) {
    const SignalGroup g = kAllSignalGroups[i];
    files_[i] = std::make_unique<util::CsvWriter>(dir + "/" + group_file_name(g), group_columns(g));
  }
}

void SignalRecorder::record(const StepRecord& r) {
  if (r.seq % static_cast<std::uint64_t>(decimation_) != 0) return;
  for (std::size_t i = 0; i < kAllSignalGroups.size(); ++i) {
    write_group_row(*files_[i], kAllSignalGroups[i], r);
  }
}

void SignalRecorder::close() {
  for (auto& f : files_) {
    if (f) f->close();
  }
}

}  // namespace amsys::sim
