// Java .properties parsing (the grammar of java.util.Properties.load). The text is decoded to
// code points first so that escapes, continuation and separators are handled on characters,
// never on bytes of a multi-byte sequence.
#include "qnav/sim/properties.hpp"

#include <algorithm>

#include "qnav/error.hpp"

namespace qnav::sim {

namespace {

constexpr char32_t kReplacement = 0xFFFD;

// Strict UTF-8 decoding (no overlongs, no surrogates, nothing above U+10FFFF); false when the
// bytes are not UTF-8, in which case the caller falls back to ISO-8859-1.
bool decode_utf8(const std::string& bytes, std::u32string& out) {
  out.clear();
  out.reserve(bytes.size());
  size_t i = 0;
  while (i < bytes.size()) {
    const auto b0 = static_cast<unsigned char>(bytes[i]);
    if (b0 < 0x80) {
      out.push_back(b0);
      ++i;
      continue;
    }
    int extra = 0;
    char32_t cp = 0, min = 0;
    if ((b0 & 0xE0) == 0xC0) {
      extra = 1, cp = b0 & 0x1F, min = 0x80;
    } else if ((b0 & 0xF0) == 0xE0) {
      extra = 2, cp = b0 & 0x0F, min = 0x800;
    } else if ((b0 & 0xF8) == 0xF0) {
      extra = 3, cp = b0 & 0x07, min = 0x10000;
    } else {
      return false;
    }
    if (i + static_cast<size_t>(extra) >= bytes.size()) return false;  // truncated sequence
    for (int k = 1; k <= extra; ++k) {
      const auto b = static_cast<unsigned char>(bytes[i + static_cast<size_t>(k)]);
      if ((b & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (b & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    out.push_back(cp);
    i += static_cast<size_t>(extra) + 1;
  }
  return true;
}

std::u32string decode_text(const std::string& bytes) {
  std::u32string out;
  if (decode_utf8(bytes, out)) return out;
  out.clear();
  for (char c : bytes) out.push_back(static_cast<unsigned char>(c));  // ISO-8859-1 is U+0000..U+00FF
  return out;
}

void append_utf8(std::string& out, char32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

bool is_blank(char32_t c) { return c == ' ' || c == '\t' || c == '\f'; }
bool is_eol(char32_t c) { return c == '\n' || c == '\r'; }

int hex_value(char32_t c) {
  if (c >= '0' && c <= '9') return static_cast<int>(c - '0');
  if (c >= 'a' && c <= 'f') return static_cast<int>(c - 'a' + 10);
  if (c >= 'A' && c <= 'F') return static_cast<int>(c - 'A' + 10);
  return -1;
}

// Resolves escapes in a key or value and encodes it as UTF-8. \u escapes are UTF-16 code units,
// so pairs are recombined here; a lone surrogate becomes U+FFFD rather than invalid UTF-8.
std::string unescape(const std::u32string& s, size_t line) {
  std::u32string units;
  units.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '\\' || i + 1 >= s.size()) {
      if (s[i] != '\\') units.push_back(s[i]);  // a trailing lone backslash is dropped, as in Java
      continue;
    }
    const char32_t c = s[++i];
    switch (c) {
      case 't': units.push_back('\t'); break;
      case 'n': units.push_back('\n'); break;
      case 'r': units.push_back('\r'); break;
      case 'f': units.push_back('\f'); break;
      case 'u': {
        char32_t value = 0;
        for (int k = 0; k < 4; ++k) {
          const int h = i + 1 < s.size() ? hex_value(s[i + 1]) : -1;
          if (h < 0) throw Error("properties line " + std::to_string(line) + ": malformed \\uXXXX escape");
          value = (value << 4) | static_cast<char32_t>(h);
          ++i;
        }
        units.push_back(value);
        break;
      }
      default: units.push_back(c);  // \: \= \# \! \\ and any other character stand for themselves
    }
  }
  std::string out;
  out.reserve(units.size());
  for (size_t i = 0; i < units.size(); ++i) {
    char32_t cp = units[i];
    if (cp >= 0xD800 && cp <= 0xDBFF && i + 1 < units.size() && units[i + 1] >= 0xDC00 && units[i + 1] <= 0xDFFF) {
      cp = 0x10000 + ((cp - 0xD800) << 10) + (units[i + 1] - 0xDC00);
      ++i;
    } else if (cp >= 0xD800 && cp <= 0xDFFF) {
      cp = kReplacement;
    }
    append_utf8(out, cp);
  }
  return out;
}

}  // namespace

std::map<std::string, std::string> parse_properties(const std::string& text) {
  const std::u32string s = decode_text(text);
  std::map<std::string, std::string> result;
  size_t i = 0, line = 1;
  const size_t n = s.size();

  // Consumes one line terminator (\n, \r or \r\n) at i, if there is one.
  auto skip_eol = [&] {
    if (i < n && s[i] == '\r') ++i;
    if (i < n && s[i] == '\n') ++i;
    ++line;
  };

  while (i < n) {
    while (i < n && is_blank(s[i])) ++i;
    if (i >= n) break;
    if (is_eol(s[i])) {
      skip_eol();
      continue;
    }
    const size_t start_line = line;
    if (s[i] == '#' || s[i] == '!') {  // comments never continue onto the next line
      while (i < n && !is_eol(s[i])) ++i;
      if (i < n) skip_eol();
      continue;
    }

    // Join the natural lines of one logical line. A line continues when it ends in an odd number
    // of backslashes; the escaping backslash is dropped and so are the next line's leading blanks.
    std::u32string logical;
    while (i < n) {
      const size_t begin = i;
      while (i < n && !is_eol(s[i])) ++i;
      size_t backslashes = 0;
      for (size_t k = i; k > begin && s[k - 1] == '\\'; --k) ++backslashes;
      const bool continues = backslashes % 2 == 1;
      logical.append(s, begin, i - begin - (continues ? 1 : 0));
      if (i < n) skip_eol();
      if (!continues) break;
      while (i < n && is_blank(s[i])) ++i;
    }

    // The key ends at the first unescaped '=', ':' or blank; blanks and at most one '=' or ':'
    // separate it from the value.
    size_t k = 0;
    while (k < logical.size()) {
      const char32_t c = logical[k];
      if (c == '\\') {
        k += 2;
        continue;
      }
      if (c == '=' || c == ':' || is_blank(c)) break;
      ++k;
    }
    k = std::min(k, logical.size());
    const std::u32string key = logical.substr(0, k);
    size_t v = k;
    while (v < logical.size() && is_blank(logical[v])) ++v;
    if (v < logical.size() && (logical[v] == '=' || logical[v] == ':')) {
      ++v;
      while (v < logical.size() && is_blank(logical[v])) ++v;
    }
    result[unescape(key, start_line)] = unescape(logical.substr(v), start_line);
  }
  return result;
}

}  // namespace qnav::sim
