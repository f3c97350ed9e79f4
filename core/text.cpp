// Safe text: valid UTF-8 without control characters, bounded (text.hpp).
#include "fjr/core/text.hpp"

#include <cstdint>
#include <cstdio>
#include <sstream>

namespace fjr {

namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD
constexpr std::string_view kEllipsis = "\xE2\x80\xA6";     // U+2026

// One character at the start of s: its code point and length in bytes, or length 0 when the
// first byte does not begin a valid UTF-8 sequence (RFC 3629, Table 3-7 of Unicode).
struct Decoded {
  std::uint32_t cp = 0;
  std::size_t len = 0;
};

Decoded decode(std::string_view s) {
  const auto b = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char c = b(0);
  if (c < 0x80) return {c, 1};
  std::size_t n = 0;
  std::uint32_t cp = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
    cp = c & 0x1Fu;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    cp = c & 0x0Fu;
    if (c == 0xE0) lo = 0xA0;  // no overlong forms
    if (c == 0xED) hi = 0x9F;  // no surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    cp = c & 0x07u;
    if (c == 0xF0) lo = 0x90;  // no overlong forms
    if (c == 0xF4) hi = 0x8F;  // nothing above U+10FFFF
  } else {
    return {};
  }
  if (s.size() < n) return {};
  for (std::size_t i = 1; i < n; ++i) {
    const unsigned char t = b(i);
    if (i == 1 ? (t < lo || t > hi) : (t < 0x80 || t > 0xBF)) return {};
    cp = (cp << 6) | (t & 0x3Fu);
  }
  return {cp, n};
}

bool is_control(std::uint32_t cp) {
  return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029 ||
         (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069);
}

}  // namespace

std::size_t utf8_length(std::string_view s) {
  return s.empty() ? 0 : decode(s).len;
}

std::string safe_text(std::string_view in, std::size_t max_bytes) {
  std::string out;
  out.reserve(in.size() < max_bytes ? in.size() : max_bytes);
  // Where the text is cut if it turns out too long: the end of the last whole character that
  // leaves room for the ellipsis.
  std::size_t cut = 0;
  const std::size_t room = max_bytes >= kEllipsis.size() ? max_bytes - kEllipsis.size() : 0;
  std::size_t i = 0;
  while (i < in.size()) {
    const Decoded d = decode(in.substr(i));
    const bool keep = d.len > 0 && !is_control(d.cp);
    const std::string_view piece = keep ? in.substr(i, d.len) : kReplacement;
    i += d.len > 0 ? d.len : 1;
    if (out.size() + piece.size() > max_bytes) {
      out.resize(max_bytes >= kEllipsis.size() ? cut : out.size());
      if (max_bytes >= kEllipsis.size()) out.append(kEllipsis);
      return out;
    }
    out.append(piece);
    if (out.size() <= room) cut = out.size();
  }
  return out;
}

std::optional<std::string> text_problem(std::string_view in) {
  std::size_t i = 0;
  while (i < in.size()) {
    const Decoded d = decode(in.substr(i));
    char buf[96];
    if (d.len == 0) {
      std::snprintf(buf, sizeof buf, "byte 0x%02x at byte %zu is not UTF-8",
                    static_cast<unsigned>(static_cast<unsigned char>(in[i])), i);
      return std::string(buf);
    }
    if (is_control(d.cp)) {
      std::snprintf(buf, sizeof buf, "control character U+%04X at byte %zu",
                    static_cast<unsigned>(d.cp), i);
      return std::string(buf);
    }
    i += d.len;
  }
  return std::nullopt;
}

bool valid_utf8(std::string_view s) {
  while (!s.empty()) {
    const std::size_t n = utf8_length(s);
    if (n == 0) return false;
    s.remove_prefix(n);
  }
  return true;
}

// Messages are one line: a key or value from the file may hold newlines or terminal escapes
// ("a\nb": 1, k: "3\n1", block scalars), which are shown escaped, and so is a byte that is not
// UTF-8 (\xff).
std::string one_line(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char ch = s[i];
    const auto u = static_cast<unsigned char>(ch);
    if (u >= 0x80) {
      if (const std::size_t n = utf8_length(std::string_view(s).substr(i)); n > 0) {
        out.append(s, i, n);
        i += n - 1;
      } else {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02x", u);
        out += buf;
      }
    } else if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string secs(double s) {
  std::ostringstream o;
  o.precision(3);
  o << s;
  return o.str();
}

}  // namespace fjr
