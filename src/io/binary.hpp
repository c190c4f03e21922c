#pragma once
// Byte images for checkpoint files (DEM and continuum): values of trivially copyable types
// appended as their bytes, vectors and strings as a u64 count then the bytes, and an FNV-1a
// checksum to detect truncated or modified files. A short or inconsistent file is an input
// error carrying the caller's context (file, key), never a read past the end.

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "core/error.hpp"

namespace liquefy::io {

/// FNV-1a over `size` bytes, continuing from `h` (so several pieces hash as one stream).
inline std::uint64_t fnv1a(const char* data, std::size_t size,
                           std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (std::size_t k = 0; k < size; ++k) {
    h ^= static_cast<unsigned char>(data[k]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

class ByteWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void put_string(const std::string& text) {
    put(static_cast<std::uint64_t>(text.size()));
    bytes.append(text);
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(static_cast<std::uint64_t>(v.size()));
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string bytes;
};

class ByteReader {
 public:
  /// Reads `data[0, end)`; `end` excludes a trailing checksum the caller has verified.
  ByteReader(const std::string& data, std::size_t end, ErrorContext context)
      : data_(data), end_(end), context_(std::move(context)) {}
  template <class T>
  void get(T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    std::memcpy(&value, data_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
  }
  void get_string(std::string& text) {
    std::uint64_t size = 0;
    get(size);
    need(size);
    text.assign(data_.data() + offset_, size);
    offset_ += size;
  }
  template <class T>
  void get_vector(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::uint64_t size = 0;
    get(size);
    if (size > (end_ - offset_) / sizeof(T)) truncated();
    v.resize(size);
    // An empty vector's data() may be null, which memcpy may not be given even for 0 bytes.
    if (size > 0) std::memcpy(v.data(), data_.data() + offset_, size * sizeof(T));
    offset_ += size * sizeof(T);
  }
  /// As get_vector, for an array whose length the file has already stated elsewhere.
  template <class T>
  void get_vector(std::vector<T>& v, std::uint64_t expected_size) {
    if (peek_size() != expected_size)
      throw input_error(
          fmt::format("corrupt checkpoint: an array holds {} entries where {} were expected",
                      peek_size(), expected_size),
          context_);
    get_vector(v);
  }
  std::uint64_t peek_size() const {
    std::uint64_t size = 0;
    need(sizeof(size));
    std::memcpy(&size, data_.data() + offset_, sizeof(size));
    return size;
  }
  bool at_end() const { return offset_ == end_; }

 private:
  void need(std::uint64_t bytes) const {
    if (bytes > end_ - offset_) truncated();
  }
  [[noreturn]] void truncated() const {
    throw input_error("corrupt checkpoint: the file is truncated", context_);
  }
  const std::string& data_;
  std::size_t end_;
  ErrorContext context_;
  std::size_t offset_ = 0;
};

}  // namespace liquefy::io
