#include "amsys/util/csv.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace amsys::util {

namespace {
constexpr std::size_t kBufferBytes = 1 << 16;
constexpr std::size_t kMaxField = 32;  // a double in shortest form is at most 24 characters
}  // namespace

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), buffer_(kBufferBytes + 4096), columns_(columns.size()) {
  if (columns.empty()) throw std::logic_error(path + ": a CSV needs at least one column");
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    throw std::runtime_error(path + ": cannot create file: " + std::strerror(errno));
  }
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i].find_first_of(",\n\"") != std::string::npos) {
      throw std::logic_error(path + ": column name '" + columns[i] + "' needs quoting");
    }
    header += (i ? "," : "") + columns[i];
  }
  header += '\n';
  if (std::fwrite(header.data(), 1, header.size(), file_) != header.size()) {
    throw std::runtime_error(path + ": write error");
  }
}

CsvWriter::~CsvWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see write errors.
  }
}

void CsvWriter::reserve_tail(std::size_t n) {
  if (file_ == nullptr) throw std::logic_error(path_ + ": writing to a closed CSV");
  if (used_ + n > buffer_.size()) flush();
}

void CsvWriter::separator() {
  if (in_row_ >= columns_) {
    throw std::logic_error(path_ + ": more values than the " + std::to_string(columns_) +
                           " columns");
  }
  if (in_row_ > 0) buffer_[used_++] = ',';
  ++in_row_;
}

CsvWriter& CsvWriter::add(double value) {
  reserve_tail(kMaxField);
  separator();
  if (std::isnan(value)) {
    std::memcpy(&buffer_[used_], "nan", 3);
    used_ += 3;
    return *this;
  }
  if (std::isinf(value)) {
    const char* s = value > 0 ? "inf" : "-inf";
    const std::size_t n = std::strlen(s);
    std::memcpy(&buffer_[used_], s, n);
    used_ += n;
    return *this;
  }
  const auto r = std::to_chars(&buffer_[used_], &buffer_[used_] + kMaxField, value);
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
  return *this;
}

CsvWriter& CsvWriter::add_text(std::string_view text) {
  if (text.size() > 4096) text = text.substr(0, 4096);
  reserve_tail(2 * text.size() + 3);
  separator();
  buffer_[used_++] = '"';
  for (const char c : text) {
    if (c == '"') buffer_[used_++] = '"';
    buffer_[used_++] = (c == '\n' || c == '\r') ? ' ' : c;
  }
  buffer_[used_++] = '"';
  return *this;
}

CsvWriter& CsvWriter::add(std::int64_t value) {
  reserve_tail(kMaxField);
  separator();
  const auto r = std::to_chars(&buffer_[used_], &buffer_[used_] + kMaxField, value);
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
  return *this;
}

CsvWriter& CsvWriter::add(std::uint64_t value) {
  reserve_tail(kMaxField);
  separator();
  const auto r = std::to_chars(&buffer_[used_], &buffer_[used_] + kMaxField, value);
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
  return *this;
}

void CsvWriter::end_row() {
  if (in_row_ != columns_) {
    const std::size_t got = in_row_;
    in_row_ = 0;
    throw std::logic_error(path_ + ": row with " + std::to_string(got) + " values, expected " +
                           std::to_string(columns_));
  }
  reserve_tail(1);
  buffer_[used_++] = '\n';
  in_row_ = 0;
  ++rows_;
  if (used_ >= kBufferBytes) flush();
}

void CsvWriter::flush() {
  if (file_ == nullptr) return;
  // Only whole rows go out, so a reader of a file being written never sees half a row.
  std::size_t whole = used_;
  if (in_row_ != 0) {
    while (whole > 0 && buffer_[whole - 1] != '\n') --whole;
  }
  if (whole > 0 && std::fwrite(buffer_.data(), 1, whole, file_) != whole) {
    throw std::runtime_error(path_ + ": write error: " + std::strerror(errno));
  }
  std::memmove(buffer_.data(), buffer_.data() + whole, used_ - whole);
  used_ -= whole;
  if (std::fflush(file_) != 0) throw std::runtime_error(path_ + ": write error");
}

void CsvWriter::close() {
  if (file_ == nullptr) return;
  in_row_ = 0;  // an unfinished row is dropped, whole rows are kept
  std::size_t whole = used_;
  while (whole > 0 && buffer_[whole - 1] != '\n') --whole;
  used_ = whole;
  std::FILE* f = file_;
  flush();
  file_ = nullptr;
  if (std::fclose(f) != 0) throw std::runtime_error(path_ + ": close error");
}

}  // namespace amsys::util
