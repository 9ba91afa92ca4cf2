#include "amsys/util/config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

namespace amsys::util {

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

ConfigNode ConfigNode::load_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file + ": cannot open file");
  try {
    YAML::Node root = YAML::LoadFile(file);
    if (!root.IsMap()) throw ConfigError(file + ": expected a YAML mapping at the top level");
    return ConfigNode(root, file, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " +
                      e.msg);
  }
}

ConfigNode ConfigNode::load_string(const std::string& text, const std::string& origin) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw ConfigError(origin + ": expected a YAML mapping at the top level");
    return ConfigNode(root, origin, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " +
                      e.msg);
  }
}

std::string ConfigNode::key_path(const std::string& key) const {
  if (path_.empty()) return key;
  if (key.empty()) return path_;
  return path_ + "." + key;
}

void ConfigNode::fail(const std::string& key, const std::string& problem) const {
  throw ConfigError(file_ + ": key '" + key_path(key) + "': " + problem);
}

bool ConfigNode::has(const std::string& key) const {
  return node_.IsMap() && node_[key];
}

YAML::Node ConfigNode::required(const std::string& key) const {
  if (!node_.IsMap()) fail("", "expected a mapping");
  YAML::Node n = node_[key];
  if (!n) fail(key, "missing");
  return n;
}

ConfigNode ConfigNode::child(const std::string& key) const {
  YAML::Node n = required(key);
  if (!n.IsMap()) fail(key, "expected a mapping");
  return ConfigNode(n, file_, key_path(key));
}

std::vector<ConfigNode> ConfigNode::items() const {
  if (!node_.IsSequence()) fail("", "expected a list");
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.emplace_back(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
  }
  return out;
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

double ConfigNode::number(const std::string& key) const {
  YAML::Node n = required(key);
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    fail(key, "expected a finite number");
  }
  return v;
}

double ConfigNode::positive(const std::string& key) const {
  const double v = number(key);
  if (!(v > 0.0)) fail(key, "must be positive, got " + std::to_string(v));
  return v;
}

double ConfigNode::non_negative(const std::string& key) const {
  const double v = number(key);
  if (v < 0.0) fail(key, "must not be negative, got " + std::to_string(v));
  return v;
}

double ConfigNode::number_in(const std::string& key, double lo, double hi) const {
  const double v = number(key);
  if (v < lo || v > hi) {
    fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                  std::to_string(v));
  }
  return v;
}

double ConfigNode::number_or(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

long ConfigNode::integer(const std::string& key) const {
  YAML::Node n = required(key);
  long v = 0;
  if (!n.IsScalar() || !YAML::convert<long>::decode(n, v)) fail(key, "expected an integer");
  return v;
}

long ConfigNode::integer_or(const std::string& key, long fallback) const {
  return has(key) ? integer(key) : fallback;
}

bool ConfigNode::boolean(const std::string& key) const {
  YAML::Node n = required(key);
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(key, "expected true or false");
  return v;
}

bool ConfigNode::boolean_or(const std::string& key, bool fallback) const {
  return has(key) ? boolean(key) : fallback;
}

std::string ConfigNode::text(const std::string& key) const {
  YAML::Node n = required(key);
  if (!n.IsScalar()) fail(key, "expected a string");
  return n.as<std::string>();
}

std::string ConfigNode::text_or(const std::string& key, const std::string& fallback) const {
  return has(key) ? text(key) : fallback;
}

std::vector<double> ConfigNode::numbers(const std::string& key) const {
  YAML::Node n = required(key);
  if (!n.IsSequence()) fail(key, "expected a list of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v)) {
      fail(key, "element " + std::to_string(i) + " is not a finite number");
    }
    out.push_back(v);
  }
  return out;
}

void ConfigNode::only_keys(const std::vector<std::string>& allowed) const {
  for (const std::string& k : keys()) {
    bool ok = false;
    for (const std::string& a : allowed) ok = ok || (a == k);
    if (!ok) fail(k, "unknown key");
  }
}

std::string shipped_file(const std::string& executable_path, const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!executable_path.empty()) {
    fs::path exe = fs::weakly_canonical(fs::path(executable_path), ec);
    if (ec) exe = fs::path(executable_path);
    const fs::path beside = exe.parent_path() / ".." / ".." / relative;
    if (fs::exists(beside, ec)) return beside.lexically_normal().string();
  }
  const fs::path source = fs::path(AMSYS_SOURCE_DIR) / relative;
  if (fs::exists(source, ec)) return source.string();
  return relative;
}

}  // namespace amsys::util
