#pragma once
// Text that fjr did not write itself (a string field of a sample from the wire, a scenario name,
// a path) on its way into summary.json, a log line, a plot title or an outgoing sample: made
// valid UTF-8, free of control characters and bounded in length (docs/architecture.md,
// "Failure and bad input").
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace fjr {

// The default bound of safe_text, in bytes.
inline constexpr std::size_t kMaxTextBytes = 1024;

// `in` as safe text: every byte that is not part of a valid UTF-8 sequence (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF) and every control, line-separator or
// text-direction character (U+0000-U+001F, U+007F-U+009F, U+2028, U+2029, U+202A-U+202E,
// U+2066-U+2069) is
// replaced by U+FFFD; text longer than max_bytes is cut at a character boundary and ends in
// "..." (U+2026), so that the result has at most max_bytes bytes. Valid text within the bound
// comes back unchanged.
std::string safe_text(std::string_view in, std::size_t max_bytes = kMaxTextBytes);

// True when all of `s` is valid UTF-8 (as utf8_length reads it; control characters allowed).
bool valid_utf8(std::string_view s);

// The length in bytes of the valid UTF-8 character that s starts with; 0 when s is empty or does
// not start with one.
std::size_t utf8_length(std::string_view s);

// What safe_text would replace in `in` (the length aside): the first such byte or character
// and its byte offset ("byte 0xff at byte 3 is not UTF-8", "control character U+001B at byte
// 0"); nothing when there is none.
std::optional<std::string> text_problem(std::string_view in);

// One line of text for a message: newlines, tabs, control bytes and bytes that are not UTF-8
// are shown escaped (\n, \t, \x1b, \xff); valid UTF-8 stays as it is.
std::string one_line(const std::string& s);

// Text for XML element content or a quoted attribute: & < > " as entities.
std::string xml_escape(const std::string& s);
// A duration in seconds as messages give it: 3 significant digits ("0.25", "10", "1e+03").
std::string secs(double s);

}  // namespace fjr
