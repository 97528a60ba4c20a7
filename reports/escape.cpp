#include "reports/escape.hpp"

#include <cstdint>
#include <cstdio>

namespace bc::reports {
namespace {

/// One step through a UTF-8 string: a code point and its bytes, or one byte
/// that does not start a well-formed sequence (overlong forms, surrogates and
/// values past U+10FFFF count as malformed).
struct Unit {
  char32_t cp = 0;
  std::size_t len = 1;
  bool valid = false;
};

Unit Next(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  if (c < 0x80) return {c, 1, true};
  std::size_t len = 0;
  char32_t cp = 0;
  char32_t min = 0;
  if ((c & 0xE0) == 0xC0) {
    len = 2;
    cp = c & 0x1F;
    min = 0x80;
  } else if ((c & 0xF0) == 0xE0) {
    len = 3;
    cp = c & 0x0F;
    min = 0x800;
  } else if ((c & 0xF8) == 0xF0) {
    len = 4;
    cp = c & 0x07;
    min = 0x10000;
  } else {
    return {};
  }
  if (i + len > s.size()) return {};
  for (std::size_t k = 1; k < len; ++k) {
    if ((b(k) & 0xC0) != 0x80) return {};
    cp = (cp << 6) | (b(k) & 0x3F);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return {};
  return {cp, len, true};
}

bool IsControl(char32_t cp) { return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F); }

/// Code points that reorder or hide the text around them on screen
/// (bidirectional embeddings, overrides and isolates; zero-width marks).
bool IsInvisibleFormat(char32_t cp) {
  return (cp >= 0x200B && cp <= 0x200F) || (cp >= 0x202A && cp <= 0x202E) ||
         (cp >= 0x2066 && cp <= 0x2069) || cp == 0xFEFF;
}

std::string Hex(unsigned value, const char* format) {
  char buf[16];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

/// Copies `s`, handing each code point that is a control character, an
/// invisible format character or a malformed byte to `replace`.
template <typename Replace, typename Plain>
std::string Map(std::string_view s, Replace replace, Plain plain) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const Unit u = Next(s, i);
    if (!u.valid) {
      out += replace(u, static_cast<unsigned char>(s[i]));
    } else if (u.cp < 0x80) {
      plain(out, static_cast<char>(u.cp));
    } else if (IsControl(u.cp) || IsInvisibleFormat(u.cp)) {
      out += replace(u, 0);
    } else {
      out.append(s.substr(i, u.len));
    }
    i += u.len;
  }
  return out;
}

/// `\x1b` for a control or malformed byte, `\u202e` for a format character.
std::string VisibleEscape(const Unit& u, unsigned char byte) {
  if (!u.valid) return Hex(byte, "\\x%02x");
  return u.cp < 0x100 ? Hex(static_cast<unsigned>(u.cp), "\\x%02x")
                      : Hex(static_cast<unsigned>(u.cp), "\\u%04x");
}

}  // namespace

std::string TerminalText(std::string_view s) {
  return Map(s, VisibleEscape, [](std::string& out, char c) {
    if (c == '\\') {
      out += "\\\\";
    } else if (IsControl(static_cast<unsigned char>(c))) {
      out += Hex(static_cast<unsigned char>(c), "\\x%02x");
    } else {
      out += c;
    }
  });
}

std::string LatexText(std::string_view s) {
  const auto replace = [](const Unit& u, unsigned char) {
    return std::string(u.valid ? " " : "?");
  };
  return Map(s, replace, [](std::string& out, char c) {
    switch (c) {
      case '#':
      case '$':
      case '%':
      case '&':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        return;
      case '~':
        out += "\\textasciitilde{}";
        return;
      case '^':
        out += "\\textasciicircum{}";
        return;
      case '\\':
        out += "\\textbackslash{}";
        return;
      case '|':
        out += "$|$";  // text-mode '|' is not a bar in the default font encoding
        return;
      case '<':
        out += "$<$";  // likewise '<' and '>' (they print as inverted marks)
        return;
      case '>':
        out += "$>$";
        return;
      default:
        out += IsControl(static_cast<unsigned char>(c)) ? ' ' : c;
    }
  });
}

std::string MarkdownText(std::string_view s) {
  const auto replace = [](const Unit& u, unsigned char) {
    return std::string(u.valid ? " " : "?");
  };
  return Map(s, replace, [](std::string& out, char c) {
    switch (c) {
      case '|':   // would start a new column
      case '\\':  // so that an escape in the text stays visible
      case '<':   // raw HTML, e.g. a comment that hides the rest of the file
      case '>':
      case '&':  // entities
        out += '\\';
        out += c;
        return;
      default:
        out += IsControl(static_cast<unsigned char>(c)) ? ' ' : c;
    }
  });
}

bool IsPlainNumber(std::string_view s) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t start = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i - start;
  };
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mantissa = digits();
  if (i < s.size() && s[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == s.size();
}

std::string CsvCell(std::string_view s) {
  std::string text = Map(s, VisibleEscape, [](std::string& out, char c) {
    const bool kept = c == '\t' || c == '\n' || !IsControl(static_cast<unsigned char>(c));
    out += kept ? std::string(1, c) : Hex(static_cast<unsigned char>(c), "\\x%02x");
  });
  const bool formula_start = !s.empty() && (s[0] == '=' || s[0] == '+' || s[0] == '-' ||
                                            s[0] == '@' || s[0] == '\t' || s[0] == '\r');
  if (formula_start && s != "-" && !IsPlainNumber(s)) text.insert(0, 1, '\'');
  if (text.find_first_of(",\"\n\t") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace bc::reports
