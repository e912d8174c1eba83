#pragma once
// The exact state of a run as bytes, for checkpoints that a resumed run continues bit for bit.
// Values are written as their in-memory bits: a checkpoint is read back on the machine (and by
// the build) that wrote it, which the preparation's checkpoint header checks.
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "granmod/base/errors.hpp"

namespace granmod::dem {

class StateWriter {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void values(std::span<const T> vs) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(vs.size());
    bytes_.append(reinterpret_cast<const char*>(vs.data()), vs.size_bytes());
  }
  template <class T>
  void values(const std::vector<T>& vs) {
    values(std::span<const T>(vs));
  }
  void text(std::string_view s) {
    value<std::uint64_t>(s.size());
    bytes_.append(s);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads what a StateWriter wrote, in the same order. Throws granmod::InvalidArgument naming
/// `source` when the bytes end early or a count cannot be right.
class StateReader {
 public:
  StateReader(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}

  template <class T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    std::array<char, sizeof(T)> bits;
    std::memcpy(bits.data(), take(sizeof(T)), sizeof(T));
    return std::bit_cast<T>(bits);
  }
  template <class T>
  std::vector<T> values() {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto count = value<std::uint64_t>();
    if (count > (bytes_.size() - offset_) / sizeof(T)) fail();
    std::vector<T> vs(count);
    if (count > 0) std::memcpy(vs.data(), take(count * sizeof(T)), count * sizeof(T));
    return vs;
  }
  std::string text() {
    const auto count = value<std::uint64_t>();
    if (count > bytes_.size() - offset_) fail();
    return std::string(take(count), count);
  }
  bool at_end() const { return offset_ == bytes_.size(); }
  const std::string& source() const { return source_; }

 private:
  const char* take(std::size_t count) {
    if (count > bytes_.size() - offset_) fail();
    const char* at = bytes_.data() + offset_;
    offset_ += count;
    return at;
  }
  [[noreturn]] void fail() const { throw InvalidArgument(source_ + ": ends early or is not a granmod checkpoint"); }

  std::string_view bytes_;
  std::size_t offset_ = 0;
  std::string source_;
};

}  // namespace granmod::dem
