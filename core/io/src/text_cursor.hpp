#pragma once
// Private: a cursor over a whole file's text for the line- and token-based readers (legacy VTK,
// Gmsh): lines, white-space separated tokens, and errors that name the file.
#include <algorithm>
#include <cctype>
#include <string>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice::io_detail {

class TextCursor {
 public:
  TextCursor(std::string text, std::string source) : m_text(std::move(text)), m_source(std::move(source)) {}

  [[noreturn]] void fail(const std::string& what) const { throw InputError(fmt::format("{}: {}", m_source, what)); }
  const std::string& source() const { return m_source; }

  /// The rest of the current line, without its line ending.
  std::string line() {
    if (m_at >= m_text.size()) fail("unexpected end of file");
    const auto end = m_text.find('\n', m_at);
    std::string l = m_text.substr(m_at, end == std::string::npos ? std::string::npos : end - m_at);
    m_at = end == std::string::npos ? m_text.size() : end + 1;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    return l;
  }
  /// The next white-space separated token.
  std::string token() {
    skip_space();
    if (m_at >= m_text.size()) fail("unexpected end of file");
    const std::size_t begin = m_at;
    while (m_at < m_text.size() && !std::isspace(static_cast<unsigned char>(m_text[m_at]))) ++m_at;
    return m_text.substr(begin, m_at - begin);
  }
  /// Whether only white space is left.
  bool at_end() {
    skip_space();
    return m_at >= m_text.size();
  }
  std::size_t remaining() const { return m_text.size() - std::min(m_at, m_text.size()); }

 protected:
  void skip_space() {
    while (m_at < m_text.size() && std::isspace(static_cast<unsigned char>(m_text[m_at]))) ++m_at;
  }

  std::string m_text;
  std::string m_source;
  std::size_t m_at = 0;
};

}  // namespace warpslice::io_detail
