#pragma once
// Field-by-field copy between the project's message structs and a vendor's generated types.
// Both directions go through `copy(dst, src)`; nested messages are overloaded by each backend.

#include <array>
#include <cstddef>
#include <type_traits>

namespace amsys::transport::detail {

template <class D, class S>
requires(std::is_arithmetic_v<D>&& std::is_arithmetic_v<S>) inline void copy(D& dst, const S& src) {
  static_assert(sizeof(D) == sizeof(S), "field width differs between IDL and messages.hpp");
  dst = static_cast<D>(src);
}

template <class T, std::size_t N, class U, std::size_t M>
inline void copy(std::array<T, N>& dst, const U (&src)[M]) {
  static_assert(N == M, "array length differs between IDL and messages.hpp");
  for (std::size_t i = 0; i < N; ++i) copy(dst[i], src[i]);
}

template <class T, std::size_t N, class U, std::size_t M>
inline void copy(T (&dst)[N], const std::array<U, M>& src) {
  static_assert(N == M, "array length differs between IDL and messages.hpp");
  for (std::size_t i = 0; i < N; ++i) copy(dst[i], src[i]);
}

template <class T, std::size_t N, class U, std::size_t M>
inline void copy(std::array<T, N>& dst, const std::array<U, M>& src) {
  static_assert(N == M, "array length differs between IDL and messages.hpp");
  for (std::size_t i = 0; i < N; ++i) copy(dst[i], src[i]);
}

}  // namespace amsys::transport::detail
