#pragma once
// JSON form of every message, from the field lists of messages.hpp (amsys-topic echo/pub).

#include <nlohmann/json.hpp>

#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "amsys/transport/messages.hpp"

namespace amsys::transport {

// A JSON document that does not fit a message: the text names the field and the problem.
class MessageJsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace json_detail {

template <class T>
nlohmann::json to_json_value(const T& v);

template <class T>
void from_json_value(const nlohmann::json& j, T& v, const std::string& path);

struct ToJson {
  nlohmann::json& out;
  template <class T>
  void operator()(const char* name, const T& field, const char*) const {
    out[name] = to_json_value(field);
  }
};

template <class T>
nlohmann::json to_json_value(const T& v) {
  if constexpr (std::is_same_v<T, msg::Text64>) {
    return std::string(v.data(), strnlen(v.data(), v.size()));
  } else if constexpr (std::is_arithmetic_v<T>) {
    if constexpr (std::is_same_v<T, std::uint8_t>) return static_cast<unsigned>(v);
    return v;
  } else if constexpr (msg::Message<T>) {
    nlohmann::json obj = nlohmann::json::object();
    msg::for_each_field(v, ToJson{obj});
    return obj;
  } else {  // std::array of numbers or bools
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& x : v) arr.push_back(to_json_value(x));
    return arr;
  }
}

template <class T>
void from_json_value(const nlohmann::json& j, T& v, const std::string& path) {
  if constexpr (std::is_same_v<T, msg::Text64>) {
    if (!j.is_string()) throw MessageJsonError("field '" + path + "': expected a string");
    const std::string s = j.get<std::string>();
    if (s.size() >= v.size()) {
      throw MessageJsonError("field '" + path + "': longer than " + std::to_string(v.size() - 1) +
                             " characters");
    }
    v.fill('\0');
    std::memcpy(v.data(), s.data(), s.size());
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) throw MessageJsonError("field '" + path + "': expected true or false");
    v = j.get<bool>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number()) throw MessageJsonError("field '" + path + "': expected a number");
    v = j.get<T>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!j.is_number_integer()) throw MessageJsonError("field '" + path + "': expected an integer");
    if (std::is_unsigned_v<T> && j.is_number_integer() && !j.is_number_unsigned()) {
      throw MessageJsonError("field '" + path + "': must not be negative");
    }
    const auto wide = j.get<long long>();
    if (static_cast<long long>(static_cast<T>(wide)) != wide) {
      throw MessageJsonError("field '" + path + "': out of range");
    }
    v = static_cast<T>(wide);
  } else if constexpr (msg::Message<T>) {
    if (!j.is_object()) throw MessageJsonError("field '" + path + "': expected an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool known = false;
      msg::for_each_field(v, [&](const char* name, auto& field, const char*) {
        if (it.key() == name) {
          known = true;
          from_json_value(it.value(), field, path.empty() ? name : path + "." + name);
        }
      });
      if (!known) {
        throw MessageJsonError("unknown field '" +
                               (path.empty() ? it.key() : path + "." + it.key()) + "'");
      }
    }
  } else {
    if (!j.is_array() || j.size() != v.size()) {
      throw MessageJsonError("field '" + path + "': expected an array of " +
                             std::to_string(v.size()) + " values");
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      from_json_value(j[i], v[i], path + "[" + std::to_string(i) + "]");
    }
  }
}

}  // namespace json_detail

template <msg::Message T>
nlohmann::json to_json(const T& m) {
  return json_detail::to_json_value(m);
}

// Fields not given stay zero; unknown fields and wrong types throw MessageJsonError.
template <msg::Message T>
T from_json(const nlohmann::json& j) {
  T m{};
  json_detail::from_json_value(j, m, "");
  return m;
}

}  // namespace amsys::transport
