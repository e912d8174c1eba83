#pragma once
// Reading another code's text files: the lines, the words of a line, numbers that must be
// whole and finite, and errors that name the file, the line and the field.
#include <cstddef>
#include <string>
#include <vector>

namespace granmod::interop::detail {

/// A text file read whole, its lines without their line ends ("\r\n" or "\n").
struct TextFile {
  std::string path;
  std::vector<std::string> lines;

  /// Throws granmod::InvalidArgument ("PATH: cannot read: why") when it cannot be read.
  static TextFile read(const std::string& path);

  /// Throws granmod::InvalidArgument "PATH:LINE: what" (`line_index` counts from 0).
  [[noreturn]] void fail(std::size_t line_index, const std::string& what) const;
  /// Throws granmod::InvalidArgument "PATH: what".
  [[noreturn]] void fail(const std::string& what) const;

  /// The line's words, split at spaces, tabs and commas; `#` starts a comment.
  std::vector<std::string> words(std::size_t line_index) const;
  /// What follows the first `#` on the line, trimmed (empty when there is none).
  std::string comment(std::size_t line_index) const;

  /// A finite number, or fail naming `field`.
  double real(std::size_t line_index, const std::string& word, const std::string& field) const;
  /// A whole number (written "12", "12.0" or "1.2e1"), or fail naming `field`.
  long long whole(std::size_t line_index, const std::string& word, const std::string& field) const;
};

/// Whether `word` reads as a number whole (strtod consumes all of it).
bool is_number(const std::string& word);

}  // namespace granmod::interop::detail
