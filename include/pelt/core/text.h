#pragma once
// Pieces of messages shared by every parser and command, so each is written one way: bytes
// taken from a file shown safely, numbers shown compactly, and the nearest known name offered
// for a misspelt one.

#include <string>
#include <string_view>
#include <vector>

namespace pelt {

// `bytes` with everything that is not printable text escaped: control characters and bytes that
// are not part of valid UTF-8 as \xNN (tab, CR and LF as \t, \r, \n), so a binary file never puts
// raw bytes on the user's terminal.
std::string printable(std::string_view bytes);

// 'abc': at most `max_chars` bytes of `bytes`, made printable and quoted, "..." marking a cut.
std::string quote_bytes(std::string_view bytes, size_t max_chars = 40);

// A number for a message: an integer up to 15 digits as its digits, anything else with 6
// significant digits ("1e+300", never 300 digits), "nan" and "inf" as such.
std::string compact_number(double v);

// Edit distance: insertions, deletions, substitutions and transpositions of neighbours each
// count one (optimal string alignment).
size_t edit_distance(std::string_view a, std::string_view b);

// The candidate nearest to `word` when it is near enough to be a likely misspelling (at most
// one edit in three letters, at least one; a case-only difference always is, and so is a word of
// three letters or more that the name begins with); "" otherwise.
std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates);

// " (did you mean 'fov_deg'?)" for the nearest candidate, or "" when none is near.
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace pelt
