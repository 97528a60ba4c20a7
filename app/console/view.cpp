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

std::string View::Text() const {
  std::string s;
  for (const Line& l : lines) s += l.Text() + "\n";
  for (const Line& l : pinned) s += l.Text() + "\n";
  for (const ImagePanel& p : images) s += "[" + p.caption + "]\n";
  return s;
}

}  // namespace bc::app::console
