#pragma once
// One CSV per topic, its columns expanded from the message field lists of
// amsys/transport/messages.hpp: a scalar field is "name[unit]", an array "name[i][unit]", a
// nested message "payload.name[unit]"; then "recv_ns[ns]", the recorder's monotonic receive time.
// A text field (Health.last_error) is one quoted column "name[text]".

#include <algorithm>
#include <array>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "amsys/transport/messages.hpp"
#include "amsys/util/csv.hpp"

namespace amsys::record {

namespace detail {

template <class T>
struct IsStdArray : std::false_type {};
template <class E, std::size_t N>
struct IsStdArray<std::array<E, N>> : std::true_type {};

template <class T>
void add_columns(const std::string& name, const char* unit, std::vector<std::string>& out) {
  if constexpr (std::is_same_v<T, msg::Text64>) {
    out.push_back(name + "[text]");
  } else if constexpr (msg::Message<T>) {
    const T m{};
    msg::for_each_field(m, [&](const char* field, const auto& v, const char* u) {
      add_columns<std::decay_t<decltype(v)>>(name + "." + field, u, out);
    });
  } else if constexpr (IsStdArray<T>::value) {
    for (std::size_t i = 0; i < std::tuple_size_v<T>; ++i) {
      out.push_back(name + "[" + std::to_string(i) + "][" + unit + "]");
    }
  } else {
    out.push_back(name + "[" + unit + "]");
  }
}

template <class T>
void add_value(util::CsvWriter& w, const T& v) {
  if constexpr (std::is_same_v<T, msg::Text64>) {
    const auto end = std::find(v.begin(), v.end(), '\0');  // NUL-terminated, or all 64 bytes
    w.add_text(std::string_view(v.data(), static_cast<std::size_t>(end - v.begin())));
  } else if constexpr (msg::Message<T>) {
    msg::for_each_field(v, [&](const char*, const auto& f, const char*) { add_value(w, f); });
  } else if constexpr (IsStdArray<T>::value) {
    for (const auto& x : v) add_value(w, x);
  } else if constexpr (std::is_same_v<T, bool>) {
    w.add(v);
  } else if constexpr (std::is_floating_point_v<T>) {
    w.add(static_cast<double>(v));
  } else if constexpr (std::is_unsigned_v<T>) {
    w.add(static_cast<std::uint64_t>(v));
  } else {
    w.add(static_cast<std::int64_t>(v));
  }
}

}  // namespace detail

// Header of the CSV of message type T.
template <msg::Message T>
std::vector<std::string> topic_columns() {
  std::vector<std::string> out;
  const T m{};
  msg::for_each_field(m, [&](const char* field, const auto& v, const char* unit) {
    detail::add_columns<std::decay_t<decltype(v)>>(field, unit, out);
  });
  out.push_back("recv_ns[ns]");
  return out;
}

// Appends one row: the fields of `m` in IDL order, then `recv_ns`.
template <msg::Message T>
void add_topic_row(util::CsvWriter& w, const T& m, std::int64_t recv_ns) {
  msg::for_each_field(m, [&](const char*, const auto& f, const char*) { detail::add_value(w, f); });
  w.add(recv_ns);
  w.end_row();
}

// The CSV of one topic, written from the reader's callback thread. stop() stops taking samples,
// writes out every row taken and closes the file: what was received before it is in the file.
class TopicFile {
 public:
  virtual ~TopicFile() = default;
  virtual void stop() = 0;
  // Writes out the whole rows taken so far (the recorder does it every second, so that a SIGKILL
  // loses at most the last second of a CSV, never a part of a row).
  virtual void flush() = 0;
  virtual std::size_t rows() const = 0;
  // Samples that arrived after stop(): not taken, counted so that the log tells them apart.
  virtual std::size_t after_stop() const = 0;
  virtual const std::string& path() const = 0;
};

template <msg::Message T>
class TopicCsv final : public TopicFile {
 public:
  explicit TopicCsv(const std::string& path) : csv_(path, topic_columns<T>()) {}

  // False once stopped (the sample is not taken).
  bool write(const T& m, std::int64_t recv_ns) {
    std::lock_guard lock(mutex_);
    if (stopped_) {
      ++after_stop_;
      return false;
    }
    add_topic_row(csv_, m, recv_ns);
    return true;
  }

  void stop() override {
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    stopped_ = true;
    csv_.close();
  }
  void flush() override {
    std::lock_guard lock(mutex_);
    if (!stopped_) csv_.flush();
  }
  std::size_t rows() const override {
    std::lock_guard lock(mutex_);
    return csv_.rows();
  }
  std::size_t after_stop() const override {
    std::lock_guard lock(mutex_);
    return after_stop_;
  }
  const std::string& path() const override { return csv_.path(); }

 private:
  mutable std::mutex mutex_;
  bool stopped_ = false;
  std::size_t after_stop_ = 0;
  util::CsvWriter csv_;
};

}  // namespace amsys::record
