#pragma once
// CSV time series written incrementally to "<name>.partial" and renamed atomically to the
// final name by finalize(), so a crash never leaves a half file under the final name.
// If the writer is destroyed without finalize() (exception, Ctrl-C path that forgot), the
// partial file is kept under the .partial name for inspection.

#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace liquefy::io {

/// One column of a results file and what it holds, for the generated column lists of
/// docs/results.md (`liquefy columns`). Names carry their unit: "p_kpa", "time_s", "eps_a"
/// (dimensionless has none); compression is positive.
struct ColumnDoc {
  std::string name;
  std::string description;
};

/// Column names carry their unit: "p_kpa", "time_s", "eps_a" (dimensionless has none).
class CsvWriter {
 public:
  CsvWriter(std::filesystem::path final_path, std::vector<std::string> columns,
            std::size_t flush_every_rows = 256);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  CsvWriter(CsvWriter&&) noexcept;

  /// One row; size must equal the number of columns (internal error otherwise).
  void row(std::span<const double> values);
  void row(std::initializer_list<double> values) {
    row(std::span<const double>(values.begin(), values.size()));
  }
  /// Flushes buffered rows to the partial file (also done every flush_every_rows).
  void flush();
  /// Flush, fsync, close and rename to the final path. Idempotent.
  void finalize();

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return rows_; }
  const std::filesystem::path& final_path() const { return final_path_; }
  std::filesystem::path partial_path() const;

 private:
  std::filesystem::path final_path_;
  std::vector<std::string> columns_;
  std::size_t flush_every_;
  std::size_t rows_ = 0;
  std::size_t unflushed_ = 0;
  std::FILE* file_ = nullptr;
  std::string buffer_;
};

/// Writes text to `path` atomically (temporary file in the same folder + rename).
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace liquefy::io
