#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace amsys::util {

// The project's one CSV writer (amsys-sim, amsys-record): a header row, then rows of numbers.
// Columns carry their unit in the name, "x[m]", "F1[N]". Doubles are written in the shortest
// form that reads back to the same bits (std::to_chars), so equal runs give byte-identical files
// and a reader recovers every value exactly. Rows go to a buffer flushed in large blocks: no heap
// allocation per row after construction.
class CsvWriter {
 public:
  // Creates (truncates) `path`; throws std::runtime_error naming it when it cannot be opened.
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  CsvWriter& add(double value);
  CsvWriter& add(std::int64_t value);
  CsvWriter& add(std::uint64_t value);
  CsvWriter& add(int value) { return add(static_cast<std::int64_t>(value)); }
  CsvWriter& add(bool value) { return add(static_cast<std::int64_t>(value ? 1 : 0)); }
  // A text field, always quoted (RFC 4180: a quote doubled); line breaks become spaces, so a
  // row stays one line. At most 4096 bytes of it are written.
  CsvWriter& add_text(std::string_view text);
  template <typename Vector>
  CsvWriter& add_all(const Vector& values) {
    for (int i = 0; i < static_cast<int>(values.size()); ++i) add(static_cast<double>(values[i]));
    return *this;
  }
  // Ends the row; throws std::logic_error if it does not have one value per column.
  void end_row();

  // Writes the buffer out and fflush()es; throws std::runtime_error on a write error.
  void flush();
  // Flushes and closes; further use throws. Called by the destructor (which never throws).
  void close();

  std::size_t columns() const { return columns_; }
  std::size_t rows() const { return rows_; }
  const std::string& path() const { return path_; }

 private:
  void separator();
  void reserve_tail(std::size_t n);
  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  std::size_t columns_ = 0;
  std::size_t in_row_ = 0;
  std::size_t rows_ = 0;
};

}  // namespace amsys::util
