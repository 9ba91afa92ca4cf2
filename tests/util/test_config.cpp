#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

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

// shipped_file(): where an executable finds the project's default config files.
class ShippedFile : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::filesystem::temp_directory_path() /
            ("amsys_shipped_file_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_ / "build" / "bin");
    std::ofstream(root_ / "build" / "bin" / "amsys-tool") << "";
  }
  void TearDown() override { std::filesystem::remove_all(root_); }
  std::string exe() const { return (root_ / "build" / "bin" / "amsys-tool").string(); }
  std::filesystem::path root_;
};

TEST_F(ShippedFile, BesideTheBuildComesBeforeTheCheckout) {
  // The checkout has deploy/config/vehicle.yaml too: the copy beside the build wins.
  std::filesystem::create_directories(root_ / "deploy" / "config");
  std::ofstream(root_ / "deploy" / "config" / "vehicle.yaml") << "mass: 1\n";
  const std::string found = amsys::util::shipped_file(exe(), "deploy/config/vehicle.yaml");
  EXPECT_TRUE(std::filesystem::equivalent(found, root_ / "deploy" / "config" / "vehicle.yaml"))
      << found;
}

TEST_F(ShippedFile, TheCheckoutWhenNothingIsBesideTheBuild) {
  const std::string found = amsys::util::shipped_file(exe(), "deploy/config/vehicle.yaml");
  const std::filesystem::path checkout =
      std::filesystem::path(AMSYS_SOURCE_DIR) / "deploy" / "config" / "vehicle.yaml";
  ASSERT_TRUE(std::filesystem::exists(checkout));
  EXPECT_TRUE(std::filesystem::exists(found)) << found;
  EXPECT_TRUE(std::filesystem::equivalent(found, checkout)) << found;
}

TEST_F(ShippedFile, TheRelativePathAsGivenWhenFoundNowhere) {
  // Returned as given, so that the error of whoever opens it names the file.
  EXPECT_EQ(amsys::util::shipped_file(exe(), "deploy/config/no-such-file.yaml"),
            "deploy/config/no-such-file.yaml");
  EXPECT_EQ(amsys::util::shipped_file("", "deploy/config/no-such-file.yaml"),
            "deploy/config/no-such-file.yaml");
}
