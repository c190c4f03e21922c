#include "io/csv.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

#include "core/cancel.hpp"
#include "core/error.hpp"

namespace liquefy::io {

namespace {

Error io_error(const std::string& what, const std::filesystem::path& path) {
  ErrorContext c;
  c.file = path.string();
  return {ErrorKind::io, fmt::format("{}: {}", what, std::strerror(errno)), c};
}

void append_number(std::string& out, double x) {
  if (std::isnan(x)) {
    out += "nan";
    return;
  }
  if (std::isinf(x)) {
    out += x > 0 ? "inf" : "-inf";
    return;
  }
  // Same text as printf("%.10g"), without printf's locale and format-string overhead.
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, x, std::chars_format::general, 10);
  out.append(text, result.ptr);
}

/// Makes a rename durable: the directory entry itself must reach the disk.
void fsync_directory(const std::filesystem::path& dir) {
  const std::string d = dir.empty() ? "." : dir.string();
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void ensure_parent(const std::filesystem::path& path) {
  if (path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) {
      ErrorContext c;
      c.file = path.parent_path().string();
      throw Error(ErrorKind::io, "cannot create folder: " + ec.message(), c);
    }
  }
}

}  // namespace

CsvWriter::CsvWriter(std::filesystem::path final_path, std::vector<std::string> columns,
                     std::size_t flush_every_rows)
    : final_path_(std::move(final_path)),
      columns_(std::move(columns)),
      flush_every_(flush_every_rows == 0 ? 1 : flush_every_rows) {
  if (columns_.empty()) {
    throw Error(ErrorKind::internal, "CSV writer needs at least one column",
                {final_path_.string()});
  }
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    const std::string& name = columns_[i];
    // Readers split on commas and lines and look columns up by name.
    const bool malformed = name.empty() || name.find_first_of(",\n\r\"") != std::string::npos;
    const bool repeated =
        std::find(columns_.begin(), columns_.begin() + static_cast<std::ptrdiff_t>(i), name) !=
        columns_.begin() + static_cast<std::ptrdiff_t>(i);
    if (malformed || repeated) {
      throw Error(ErrorKind::internal,
                  fmt::format("CSV column name '{}' is {}", name,
                              repeated ? "repeated" : "empty or has , \" or a newline"),
                  {final_path_.string()});
    }
  }
  ensure_parent(final_path_);
  // A stale final file from an earlier run must not pass for this run's result.
  std::error_code ec;
  std::filesystem::remove(final_path_, ec);
  const std::filesystem::path partial = partial_path();
  file_ = std::fopen(partial.c_str(), "wb");
  if (file_ == nullptr) throw io_error("cannot open for writing", partial);
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i > 0) buffer_ += ',';
    buffer_ += columns_[i];
  }
  buffer_ += '\n';
}

CsvWriter::CsvWriter(CsvWriter&& other) noexcept
    : final_path_(std::move(other.final_path_)),
      columns_(std::move(other.columns_)),
      flush_every_(other.flush_every_),
      rows_(other.rows_),
      unflushed_(other.unflushed_),
      file_(other.file_),
      buffer_(std::move(other.buffer_)) {
  other.file_ = nullptr;
  other.buffer_.clear();
}

CsvWriter::~CsvWriter() {
  if (file_ == nullptr) return;
  // Not finalized: keep what we have under the .partial name, never the final one.
  if (!buffer_.empty()) std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  std::fclose(file_);
}

std::filesystem::path CsvWriter::partial_path() const {
  std::filesystem::path p = final_path_;
  p += ".partial";
  return p;
}

void CsvWriter::row(std::span<const double> values) {
  if (values.size() != columns_.size()) {
    throw Error(ErrorKind::internal,
                fmt::format("CSV row has {} values for {} columns", values.size(), columns_.size()),
                {final_path_.string()});
  }
  if (file_ == nullptr) {
    throw Error(ErrorKind::internal, "CSV row written after finalize()", {final_path_.string()});
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) buffer_ += ',';
    append_number(buffer_, values[i]);
  }
  buffer_ += '\n';
  ++rows_;
  if (++unflushed_ >= flush_every_) flush();
}

void CsvWriter::flush() {
  if (file_ == nullptr) return;
  if (!buffer_.empty()) {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
      throw io_error("write failed", partial_path());
    }
    buffer_.clear();
  }
  if (std::fflush(file_) != 0) throw io_error("write failed", partial_path());
  unflushed_ = 0;
}

void CsvWriter::finalize() {
  if (file_ == nullptr) return;
  const cancel::Finalising finalising;  // a repeated Ctrl-C must not leave the .partial name
  flush();
  const bool synced = ::fsync(::fileno(file_)) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!synced || !closed) throw io_error("cannot write to disk", partial_path());
  std::error_code ec;
  std::filesystem::rename(partial_path(), final_path_, ec);
  if (ec) {
    ErrorContext c;
    c.file = final_path_.string();
    throw Error(ErrorKind::io, "cannot rename the finished file: " + ec.message(), c);
  }
  fsync_directory(final_path_.parent_path());
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const cancel::Finalising finalising;
  ensure_parent(path);
  std::filesystem::path temp = path;
  temp += fmt::format(".tmp{}", ::getpid());
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) throw io_error("cannot open for writing", temp);
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!written || !flushed || !closed) {
    const Error e = io_error("write failed", temp);
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    throw e;
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    ErrorContext c;
    c.file = path.string();
    throw Error(ErrorKind::io, "cannot rename the finished file: " + ec.message(), c);
  }
  fsync_directory(path.parent_path());
}

}  // namespace liquefy::io
