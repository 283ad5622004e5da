#include <pelt/core/text.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace pelt {
namespace {

// Length of the valid UTF-8 sequence starting at s[i] (2 to 4), or 0 when there is none.
size_t utf8_length(std::string_view s, size_t i) {
  const auto c = static_cast<unsigned char>(s[i]);
  size_t n = 0;
  uint32_t cp = 0;
  if (c >= 0xc2 && c <= 0xdf)
    n = 2, cp = c & 0x1f;
  else if (c >= 0xe0 && c <= 0xef)
    n = 3, cp = c & 0x0f;
  else if (c >= 0xf0 && c <= 0xf4)
    n = 4, cp = c & 0x07;
  else
    return 0;
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    const auto d = static_cast<unsigned char>(s[i + k]);
    if ((d & 0xc0) != 0x80) return 0;
    cp = cp << 6 | (d & 0x3f);
  }
  // Overlong forms, surrogates and code points past U+10FFFF are not valid; C1 controls are not
  // printable.
  if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff)) ||
      (cp >= 0xd800 && cp <= 0xdfff) || (cp >= 0x80 && cp < 0xa0))
    return 0;
  return n;
}

char lower(char c) {
  return char(std::tolower(static_cast<unsigned char>(c)));
}

}  // namespace

std::string printable(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += char(c), ++i;
    } else if (c == '\t' || c == '\r' || c == '\n') {
      out += c == '\t' ? "\\t" : c == '\r' ? "\\r" : "\\n", ++i;
    } else if (const size_t n = c >= 0x80 ? utf8_length(s, i) : 0) {
      out.append(s.substr(i, n)), i += n;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(c));
      out += buf, ++i;
    }
  }
  return out;
}

std::string quote_bytes(std::string_view bytes, size_t max_chars) {
  size_t cut = std::min(bytes.size(), max_chars);
  // Never cut inside a UTF-8 sequence (its head would be shown as \xNN).
  while (cut > 0 && cut < bytes.size() && (static_cast<unsigned char>(bytes[cut]) & 0xc0) == 0x80) --cut;
  std::string out(1, '\'');
  out += printable(bytes.substr(0, cut));
  out += cut < bytes.size() ? "...'" : "'";
  return out;
}

std::string compact_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  char buf[64];
  if (v == std::floor(v) && std::abs(v) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v == 0 ? 0.0 : v);
  else
    std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

size_t edit_distance(std::string_view a, std::string_view b) {
  // Three rows of the dynamic programme: two back for transpositions.
  std::vector<size_t> prev2(b.size() + 1), prev(b.size() + 1), row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({prev[j] + 1, row[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        row[j] = std::min(row[j], prev2[j - 2] + 1);
    }
    std::swap(prev2, prev);
    std::swap(prev, row);
  }
  return prev[b.size()];
}

std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates) {
  std::string lowered(word);
  for (char& c : lowered) c = lower(c);
  const size_t allowed = std::max<size_t>(1, word.size() / 3);
  std::string best;
  size_t best_d = allowed + 1;
  for (const std::string& c : candidates) {
    if (c == word) continue;
    std::string lc = c;
    for (char& ch : lc) ch = lower(ch);
    // A difference of case alone is the nearest there is; a word the name begins with (fov for
    // fov_deg) is as near as one edit.
    const bool prefix =
        lowered.size() >= 3 && lc.size() > lowered.size() && lc.compare(0, lowered.size(), lowered) == 0;
    const size_t d = lc == lowered ? 0 : prefix ? 1 : edit_distance(lowered, lc);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string n = nearest_name(word, candidates);
  if (n.empty()) return {};
  std::string out = " (did you mean '";
  out += n;
  out += "'?)";
  return out;
}

}  // namespace pelt
