#pragma once
// Gives every field of a message a distinct, non-zero value, so a round trip that drops,
// swaps or truncates any field is caught.
#include <cstring>
#include <string>
#include <type_traits>

#include "amsys/transport/messages.hpp"

namespace amsys::test {

struct Filler {
  int counter = 1;
  template <class T>
  void value(T& v) {
    ++counter;
    if constexpr (std::is_same_v<T, msg::Text64>) {
      const std::string s = "field-" + std::to_string(counter);
      v.fill('\0');
      std::memcpy(v.data(), s.data(), s.size());
    } else if constexpr (std::is_same_v<T, bool>) {
      v = (counter % 2) == 0;
    } else if constexpr (std::is_floating_point_v<T>) {
      v = counter * 1.25 + 0.001 * counter * counter;  // not representable in float
    } else if constexpr (std::is_integral_v<T>) {
      v = static_cast<T>(counter % 200 + 1);
      if constexpr (sizeof(T) == 8) v = static_cast<T>(counter) * 1000000007LL + 3;
    } else if constexpr (msg::Message<T>) {
      msg::for_each_field(v, [&](const char*, auto& f, const char*) { value(f); });
    } else {
      for (auto& x : v) value(x);
    }
  }
};

template <msg::Message T>
T filled(int seed = 1) {
  T m{};
  Filler f{seed};
  f.value(m);
  return m;
}

}  // namespace amsys::test
