#include "app/console/view.hpp"

#include "reports/escape.hpp"

namespace bc::app::console {

Line& Line::Add(std::string_view text, Style style) {
  spans.push_back({reports::TerminalText(text), style});
  return *this;
}

std::string Line::Text() const {
  std::string s;
  for (const Span& sp : spans) s += sp.text;
  return s;
}

namespace {
struct Glyph {
  std::string text;  // one character (UTF-8), already escaped
  Style style;
};

int Columns(const Line& line) {
  int n = 0;
  for (const Span& sp : line.spans) {
    for (const unsigned char c : sp.text) n += (c & 0xC0) != 0x80;
  }
  return n;
}
}  // namespace

std::vector<Line> WrapLine(const Line& line, int width) {
  if (width <= 0 || Columns(line) <= width) return {line};
  std::vector<Glyph> g;
  for (const Span& sp : line.spans) {
    for (std::size_t i = 0; i < sp.text.size(); ++i) {
      if ((static_cast<unsigned char>(sp.text[i]) & 0xC0) == 0x80 && !g.empty()) {
        g.back().text += sp.text[i];
      } else {
        g.push_back({std::string(1, sp.text[i]), sp.style});
      }
    }
  }
  // The value's column: past the first run of two or more spaces.
  int indent = 2;
  for (std::size_t i = 0; i + 1 < g.size(); ++i) {
    if (g[i].text == " " && g[i + 1].text == " ") {
      std::size_t j = i;
      while (j < g.size() && g[j].text == " ") ++j;
      if (j < g.size()) indent = static_cast<int>(j);
      break;
    }
  }
  if (indent * 2 > width) indent = std::min(2, width / 2);
  std::vector<Line> rows;
  std::size_t at = 0;
  bool first = true;
  while (at < g.size()) {
    const int room = first ? width : width - indent;
    std::size_t end = std::min(g.size(), at + static_cast<std::size_t>(room));
    std::size_t next = end;
    if (end < g.size()) {
      // The last space within the row that has text before it.
      std::size_t brk = end;
      while (brk > at && g[brk].text != " ") --brk;
      std::size_t text_end = brk;
      while (text_end > at && g[text_end - 1].text == " ") --text_end;
      if (brk > at && text_end > at) {
        end = text_end;
        next = brk;
      }
    }
    Line row;
    if (!first) row.AddEscaped(std::string(indent, ' '));
    for (std::size_t i = at; i < end; ++i) {
      if (!row.spans.empty() && row.spans.back().style == g[i].style) {
        row.spans.back().text += g[i].text;
      } else {
        row.AddEscaped(g[i].text, g[i].style);
      }
    }
    rows.push_back(std::move(row));
    at = next;
    while (at < g.size() && g[at].text == " ") ++at;
    first = false;
  }
  return rows;
}

std::string View::Text() const {
  std::string s;
  for (const Line& l : lines) s += l.Text() + "\n";
  for (const Line& l : pinned) s += l.Text() + "\n";
  for (const ImagePanel& p : images) s += "[" + p.caption + "]\n";
  return s;
}

}  // namespace bc::app::console
