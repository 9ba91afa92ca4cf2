#pragma once
// What the latency tests share: a fresh folder, JSON files, and what any run's `latency` entry
// must satisfy.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace amsys::test {

namespace fs = std::filesystem;

inline fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  nlohmann::json j;
  if (in) in >> j;
  return j;
}

inline std::uint64_t u64(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<std::uint64_t>() : 0;
}

// What any run's latency entry must satisfy: every series of the loop measured, percentiles in
// order, and the loop's count equal to the periods with a fresh command plus the late commands.
inline void expect_sane(const nlohmann::json& latency, std::uint64_t min_periods) {
  ASSERT_TRUE(latency.is_object()) << "no latency entry";
  for (const char* s : {"loop", "plant_to_estimator", "estimator", "estimator_to_controller",
                        "controller", "controller_to_plant"}) {
    SCOPED_TRACE(s);
    const nlohmann::json& r = latency[s];
    ASSERT_TRUE(r.is_object());
    ASSERT_GT(u64(r, "count"), 0u);
    EXPECT_GE(r["min_us"].get<double>(), 0.0);
    EXPECT_LE(r["min_us"].get<double>(), r["p50_us"].get<double>());
    EXPECT_LE(r["p50_us"].get<double>(), r["p99_us"].get<double>());
    EXPECT_LE(r["p99_us"].get<double>(), r["p999_us"].get<double>());
    EXPECT_LE(r["p999_us"].get<double>(), r["max_us"].get<double>());
    EXPECT_FALSE(r.contains("negative")) << "one host, one clock: no negative duration";
  }
  const nlohmann::json& loop = latency["loop"];
  EXPECT_GT(loop["p50_us"].get<double>(), 0.0);
  // The loop is its three hops and two services' compute: more than its first hop.
  EXPECT_GT(loop["p50_us"].get<double>(), latency["plant_to_estimator"]["p50_us"].get<double>());
  const std::uint64_t periods = u64(latency, "periods");
  EXPECT_GE(periods, min_periods);
  EXPECT_EQ(u64(loop, "count"), periods - u64(latency, "periods_without_fresh_command") +
                                    u64(latency, "late_commands"));
  // Every hop's count is that of the commands received with the stamps.
  EXPECT_EQ(u64(latency["controller_to_plant"], "count"), u64(loop, "count"));
}

}  // namespace amsys::test
