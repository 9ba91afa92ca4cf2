#include <gtest/gtest.h>

#include "amsys/util/config.hpp"

using amsys::ConfigError;
using amsys::util::ConfigNode;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, MissingKeyIsNamedWithItsPath) {
  const ConfigNode root = ConfigNode::load_string("body:\n  mass: 1.0\n", "vehicle.yaml");
  const std::string msg = error_of([&] { root.child("body").number("inertia"); });
  EXPECT_EQ(msg, "vehicle.yaml: key 'body.inertia': missing");
}

TEST(Config, NegativeValueRefusedWhereOnlyPositiveMakesSense) {
  const ConfigNode root = ConfigNode::load_string("mass: -2\n", "v.yaml");
  EXPECT_NE(error_of([&] { root.positive("mass"); }).find("key 'mass': must be positive"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(root.number("mass"), -2.0);
}

TEST(Config, NonNumberAndWrongLengthRefused) {
  const ConfigNode root = ConfigNode::load_string("a: hello\nb: [1, 2]\n", "x.yaml");
  EXPECT_NE(error_of([&] { root.number("a"); }).find("expected a finite number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { root.fixed_numbers<3>("b"); }).find("expected 3 numbers, got 2"),
            std::string::npos);
  EXPECT_EQ((root.fixed_numbers<2>("b")), (std::array<double, 2>{1.0, 2.0}));
}

TEST(Config, UnknownKeyAndMissingFileAndBadYamlRefused) {
  const ConfigNode root = ConfigNode::load_string("mass: 1\nmas: 2\n", "y.yaml");
  EXPECT_EQ(error_of([&] { root.only_keys({"mass"}); }), "y.yaml: key 'mas': unknown key");
  EXPECT_EQ(error_of([] { ConfigNode::load_file("/nonexistent/amsys.yaml"); }),
            "/nonexistent/amsys.yaml: cannot open file");
  EXPECT_NE(error_of([] { ConfigNode::load_string("a: [1, 2\n", "z.yaml"); }).find("invalid YAML"),
            std::string::npos);
}
