#include "text_lines.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "granmod/base/errors.hpp"
#include "granmod/io/read_file.hpp"

namespace granmod::interop::detail {

TextFile TextFile::read(const std::string& path) {
  std::string contents;
  try {
    contents = io::read_text_file(path);
  } catch (const std::runtime_error& error) {
    throw InvalidArgument(error.what());
  }
  TextFile file{path, {}};
  std::istringstream in(std::move(contents));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    file.lines.push_back(std::move(line));
  }
  return file;
}

void TextFile::fail(std::size_t line_index, const std::string& what) const {
  throw InvalidArgument(path + ":" + std::to_string(line_index + 1) + ": " + what);
}

void TextFile::fail(const std::string& what) const { throw InvalidArgument(path + ": " + what); }

std::vector<std::string> TextFile::words(std::size_t line_index) const {
  const std::string& line = lines[line_index];
  std::vector<std::string> out;
  std::string word;
  for (const char c : line) {
    if (c == '#') break;
    if (c == ' ' || c == '\t' || c == ',') {
      if (!word.empty()) out.push_back(std::move(word));
      word.clear();
    } else {
      word.push_back(c);
    }
  }
  if (!word.empty()) out.push_back(std::move(word));
  return out;
}

std::string TextFile::comment(std::size_t line_index) const {
  const std::string& line = lines[line_index];
  const auto hash = line.find('#');
  if (hash == std::string::npos) return {};
  const auto first = line.find_first_not_of(" \t", hash + 1);
  if (first == std::string::npos) return {};
  const auto last = line.find_last_not_of(" \t");
  return line.substr(first, last - first + 1);
}

bool is_number(const std::string& word) {
  if (word.empty()) return false;
  char* end = nullptr;
  errno = 0;
  std::strtod(word.c_str(), &end);
  return end == word.c_str() + word.size();
}

double TextFile::real(std::size_t line_index, const std::string& word, const std::string& field) const {
  char* end = nullptr;
  const double value = std::strtod(word.c_str(), &end);
  if (word.empty() || end != word.c_str() + word.size()) fail(line_index, field + ": not a number: '" + word + "'");
  if (!std::isfinite(value)) fail(line_index, field + ": must be finite, got '" + word + "'");
  return value;
}

long long TextFile::whole(std::size_t line_index, const std::string& word, const std::string& field) const {
  const double value = real(line_index, word, field);
  if (value != std::floor(value) || std::abs(value) > 9007199254740992.0) {
    fail(line_index, field + ": must be a whole number, got '" + word + "'");
  }
  return static_cast<long long>(value);
}

}  // namespace granmod::interop::detail
