#pragma once
// A small cursor over text for the mesh parsers: whitespace-separated tokens with line numbers,
// numbers parsed with std::from_chars (locale-independent, no allocation).

#include <pelt/core/error.h>
#include <pelt/core/text.h>

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

namespace pelt {

class TextScan {
 public:
  TextScan(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  // Next whitespace-separated token on any line; empty at end of input. Skips '#' comments
  // when `comments` is set.
  std::string_view token(bool comments = true) {
    for (;;) {
      while (pos_ < text_.size() && is_space(text_[pos_])) {
        if (text_[pos_] == '\n') ++line_;
        ++pos_;
      }
      if (comments && pos_ < text_.size() && text_[pos_] == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
        continue;
      }
      break;
    }
    const size_t b = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) && !(comments && text_[pos_] == '#')) ++pos_;
    return text_.substr(b, pos_ - b);
  }

  // Next token on the current line only; empty at the end of the line or at a comment.
  std::string_view token_on_line() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r')) ++pos_;
    if (pos_ >= text_.size() || text_[pos_] == '\n' || text_[pos_] == '#') return {};
    const size_t b = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '#') ++pos_;
    return text_.substr(b, pos_ - b);
  }

  // Skips the rest of the current line (not the newline, which the next token() counts).
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }

  // A number on the current line (`same_line`) or anywhere after (for formats that are free-form).
  double number(const char* what, bool same_line = false) {
    const std::string_view t = same_line ? token_on_line() : token();
    double v = 0;
    if (!parse_double(t, v)) fail(std::string("expected ") + what + ", got " + quote_bytes(t, 30));
    return v;
  }

  int64_t integer(const char* what, bool same_line = false) {
    const std::string_view t = same_line ? token_on_line() : token();
    int64_t v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size()) {
      fail(std::string("expected ") + what + ", got " + quote_bytes(t, 30));
    }
    return v;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_, "line " + std::to_string(line_) + ": " + what);
  }

  size_t line() const { return line_; }
  size_t pos() const { return pos_; }
  void set_pos(size_t p) { pos_ = p; }
  bool at_end() const { return pos_ >= text_.size(); }

  static bool parse_double(std::string_view t, double& v) {
    if (t.empty()) return false;
    const char* b = t.data();
    if (*b == '+') ++b;
    auto [p, ec] = std::from_chars(b, t.data() + t.size(), v);
    return ec == std::errc() && p == t.data() + t.size();
  }
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }

 private:
  std::string_view text_;
  std::string file_;
  size_t pos_ = 0;
  size_t line_ = 1;
};

}  // namespace pelt
