#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <string>
#include <vector>

#include "amsys/util/errors.hpp"

namespace amsys::util {

// A YAML node that remembers the file it came from and its key path, so that every error
// names file, key and problem: "vehicle.yaml: key 'body.mass': expected a positive number".
class ConfigNode {
 public:
  ConfigNode(YAML::Node node, std::string file, std::string path);

  // Loads a file; throws ConfigError if it is missing or not valid YAML.
  static ConfigNode load_file(const std::string& file);
  // Parses YAML text; `origin` names it in errors.
  static ConfigNode load_string(const std::string& text, const std::string& origin);

  bool has(const std::string& key) const;
  ConfigNode child(const std::string& key) const;  // required map entry
  std::vector<ConfigNode> items() const;           // required sequence
  std::vector<std::string> keys() const;           // map keys in file order
  bool is_map() const { return node_.IsMap(); }

  double number(const std::string& key) const;
  double positive(const std::string& key) const;      // > 0
  double non_negative(const std::string& key) const;  // >= 0
  double number_in(const std::string& key, double lo, double hi) const;
  double number_or(const std::string& key, double fallback) const;
  long integer(const std::string& key) const;
  long integer_or(const std::string& key, long fallback) const;
  bool boolean(const std::string& key) const;
  bool boolean_or(const std::string& key, bool fallback) const;
  std::string text(const std::string& key) const;
  std::string text_or(const std::string& key, const std::string& fallback) const;
  std::vector<double> numbers(const std::string& key) const;  // sequence of numbers

  template <std::size_t N>
  std::array<double, N> fixed_numbers(const std::string& key) const {
    const std::vector<double> v = numbers(key);
    if (v.size() != N)
      fail(key, "expected " + std::to_string(N) + " numbers, got " + std::to_string(v.size()));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
    return out;
  }

  // Refuses keys outside `allowed` (catches typos in config files).
  void only_keys(const std::vector<std::string>& allowed) const;

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& raw() const { return node_; }

 private:
  YAML::Node required(const std::string& key) const;
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

// Where a file the project ships (RELATIVE to the checkout, e.g. "deploy/config/vehicle.yaml")
// is found by default: beside the build the executable is in (<exe_dir>/../../RELATIVE, so a
// checkout moved with its build still works), else in the checkout this library was built from,
// else RELATIVE to the working directory (returned even if missing, for the error to name it).
std::string shipped_file(const std::string& executable_path, const std::string& relative);

}  // namespace amsys::util
