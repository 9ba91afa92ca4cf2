#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <string>

#include "amsys/model/params.hpp"
#include "amsys/util/errors.hpp"

using amsys::ConfigError;
using namespace amsys::model;

namespace {

std::string vehicle_text() {
  std::ifstream in(AMSYS_VEHICLE_YAML);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The shipped file with the first occurrence of `from` replaced by `to`.
std::string edited(const std::string& from, const std::string& to) {
  std::string text = vehicle_text();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "not found: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The shipped file without the (first) line containing `part`.
std::string without_line(const std::string& part) {
  std::string text = vehicle_text();
  const auto at = text.find(part);
  EXPECT_NE(at, std::string::npos) << "not found: " << part;
  if (at == std::string::npos) return text;
  const auto begin = text.rfind('\n', at) + 1;
  const auto end = text.find('\n', at);
  text.erase(begin, end - begin + 1);
  return text;
}

std::string refusal(const std::string& text) {
  try {
    parse_vehicle_params(text, "vehicle.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(VehicleParams, ShippedFileEqualsBuiltInSet) {
  const VehicleParams file = load_vehicle_params(AMSYS_VEHICLE_YAML);
  const VehicleParams& def = default_vehicle_params();
  EXPECT_EQ(file.g, def.g);
  EXPECT_EQ(file.body_mass, def.body_mass);
  EXPECT_EQ(file.body_inertia, def.body_inertia);
  EXPECT_EQ(file.d, def.d);
  EXPECT_EQ(file.kf, def.kf);
  EXPECT_EQ(file.km, def.km);
  EXPECT_EQ(file.gamma, def.gamma);
  EXPECT_EQ(file.ktau, def.ktau);
  EXPECT_EQ(file.d0, def.d0);
  EXPECT_EQ(file.base_rotation, def.base_rotation);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(file.dh[i].theta_offset, def.dh[i].theta_offset);
    EXPECT_EQ(file.dh[i].d, def.dh[i].d);
    EXPECT_EQ(file.dh[i].a, def.dh[i].a);
    EXPECT_DOUBLE_EQ(file.dh[i].alpha, def.dh[i].alpha);
  }
  EXPECT_EQ(file.link1_mass, def.link1_mass);
  EXPECT_EQ(file.lc1, def.lc1);
  EXPECT_EQ(file.link1_inertia, def.link1_inertia);
  EXPECT_EQ(file.link2_mass, def.link2_mass);
  EXPECT_EQ(file.lc2, def.lc2);
  EXPECT_EQ(file.link2_inertia, def.link2_inertia);
  EXPECT_EQ(file.u_min, def.u_min);
  EXPECT_EQ(file.u_max, def.u_max);
  EXPECT_EQ(file.payload_mass, def.payload_mass);
  EXPECT_EQ(file.noise_mean, def.noise_mean);
  EXPECT_EQ(file.noise_std, def.noise_std);
  EXPECT_EQ(file.source, AMSYS_VEHICLE_YAML);
}

TEST(VehicleParams, BuiltInSetIsTheProposedSetOfControlMd) {
  const VehicleParams& p = default_vehicle_params();
  EXPECT_NEAR(total_mass(p, false), 1.2, 1e-12);
  EXPECT_NEAR(total_mass(p, true), 1.35, 1e-12);
  EXPECT_NEAR(p.gamma[0], 0.016, 1e-5);
  EXPECT_DOUBLE_EQ(p.L1, 0.07);
  EXPECT_DOUBLE_EQ(p.L2, 0.15);
  EXPECT_NEAR(p.rotor_speed_max[0], 895.0, 0.5);
  EXPECT_EQ(p.u_max, (Vec6() << 8, 8, 8, 8, 0.7, 0.4).finished());
  EXPECT_EQ(p.u_min, (Vec6() << 0, 0, 0, 0, -0.7, -0.4).finished());
}

TEST(VehicleParams, MissingKeyIsRefusedWithItsName) {
  const std::string msg = refusal(without_line("mass: 0.085"));
  EXPECT_NE(msg.find("key 'arm.link2.mass': missing"), std::string::npos) << msg;
  const std::string msg2 = refusal(without_line("thrust_max: 8.0"));
  EXPECT_NE(msg2.find("key 'rotors.thrust_max': missing"), std::string::npos) << msg2;
}

TEST(VehicleParams, NegativeMassIsRefusedWithItsName) {
  const std::string msg = refusal(edited("mass: 1.055", "mass: -1.055"));
  EXPECT_NE(msg.find("vehicle.yaml: key 'body.mass': must be positive"), std::string::npos) << msg;
  const std::string msg2 = refusal(edited("mass: 0.150", "mass: -0.1"));
  EXPECT_NE(msg2.find("key 'payload.mass': must not be negative"), std::string::npos) << msg2;
}

TEST(VehicleParams, NonPositiveDefiniteInertiaIsRefusedWithItsName) {
  const std::string msg =
      refusal(edited("inertia: [1.5e-5, 4.0e-5, 4.0e-5]", "inertia: [1.5e-5, -4.0e-5, 4.0e-5]"));
  EXPECT_NE(msg.find("key 'arm.link1.inertia': must be positive definite"), std::string::npos)
      << msg;
  // Positive diagonal, but products of inertia make it indefinite.
  const std::string msg2 =
      refusal(edited("inertia_products: [0.0, 0.0, 0.0]", "inertia_products: [0.02, 0.0, 0.0]"));
  EXPECT_NE(msg2.find("key 'body.inertia': must be positive definite"), std::string::npos) << msg2;
  // Positive definite but not a rigid body: Izz > Ixx + Iyy.
  const std::string msg3 =
      refusal(edited("inertia: [0.0105, 0.0105, 0.020]", "inertia: [0.0105, 0.0105, 0.030]"));
  EXPECT_NE(msg3.find("key 'body.inertia': principal moments violate"), std::string::npos) << msg3;
}

TEST(VehicleParams, OtherBadValuesAreRefusedWithTheirKey) {
  EXPECT_NE(refusal(edited("thrust_max: 8.0", "thrust_max: -8")).find("'rotors.thrust_max'"),
            std::string::npos);
  EXPECT_NE(refusal(edited("torque_max: [0.7, 0.4]", "torque_max: [0.7]"))
                .find("'servos.torque_max': expected 2 numbers"),
            std::string::npos);
  EXPECT_NE(refusal(edited("base_rotation: [0, 0, 1,", "base_rotation: [0, 0, 2,"))
                .find("'arm.base_rotation': must be a rotation"),
            std::string::npos);
  EXPECT_NE(
      refusal(edited("gravity: 9.81", "gravity: 9.81\ngravty: 1")).find("'gravty': unknown key"),
      std::string::npos);
  EXPECT_NE(refusal(edited("a: 0.15", "a: -0.15")).find("'arm.dh[1].a': must be positive"),
            std::string::npos);
  EXPECT_NE(refusal(edited("noise_std: 5.0e-3", "noise_std: abc")).find("'sensors.noise_std'"),
            std::string::npos);
}

TEST(VehicleParams, MissingFileIsRefusedWithItsName) {
  try {
    load_vehicle_params("/nonexistent/vehicle.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/vehicle.yaml"), std::string::npos);
  }
}

TEST(VehicleParams, ParametersChangedInCodeAreRevalidated) {
  VehicleParams p = default_vehicle_params();
  p.km.fill(2.0 * 1.598e-7);
  finalize_vehicle_params(p);
  EXPECT_NEAR(p.gamma[2], 0.032, 2e-5);
  p.link2_mass = 0.0;
  EXPECT_THROW(finalize_vehicle_params(p), ConfigError);
}
