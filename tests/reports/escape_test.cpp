// Stored text reaching each sink: a terminal, LaTeX, Markdown and CSV. A
// hostile experiment name, placement or scorer must come out as inert text.
#include "reports/escape.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "reports/format.hpp"
#include "tests/reports/fixture.hpp"
#include "tests/reports/golden.hpp"

namespace bc::reports {
namespace {

TEST(TerminalText, ControlCharactersBecomeVisibleEscapes) {
  EXPECT_EQ(TerminalText("left"), "left");
  EXPECT_EQ(TerminalText("\x1b[2Jleft"), "\\x1b[2Jleft");
  EXPECT_EQ(TerminalText("a\nb\rc\td\x7f"), "a\\x0ab\\x0dc\\x09d\\x7f");
  EXPECT_EQ(TerminalText(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(TerminalText("back\\x1b"), "back\\\\x1b");  // a typed escape is not a real one
}

TEST(TerminalText, KeepsUtf8ButNotC1ControlsBidiOverridesOrBadBytes) {
  EXPECT_EQ(TerminalText("Bölöni µm"), "Bölöni µm");
  EXPECT_EQ(TerminalText("\xc2\x9b"
                         "2J"),
            "\\x9b2J");  // C1 CSI, UTF-8 encoded
  EXPECT_EQ(TerminalText("\x9b"
                         "2J"),
            "\\x9b2J");  // C1 CSI, raw byte
  EXPECT_EQ(TerminalText("ab\xe2\x80\xae"
                         "cd"),
            "ab\\u202ecd");                           // right-to-left override
  EXPECT_EQ(TerminalText("\xc0\xaf"), "\\xc0\\xaf");  // overlong '/'
  EXPECT_EQ(TerminalText("\xe2\x82"), "\\xe2\\x82");  // truncated sequence
}

TEST(LatexText, SpecialsArePrintedNotObeyed) {
  EXPECT_EQ(LatexText("# $ % & _ { }"), "\\# \\$ \\% \\& \\_ \\{ \\}");
  EXPECT_EQ(LatexText("~^\\"), "\\textasciitilde{}\\textasciicircum{}\\textbackslash{}");
  EXPECT_EQ(LatexText("|dx| <1>"), "$|$dx$|$ $<$1$>$");
  EXPECT_EQ(LatexText("Bölöni"), "Bölöni");
}

TEST(LatexText, LineBreaksCannotEndACommentOrAParagraph) {
  const std::string out = LatexText("x\n\\input{/etc/passwd}\r\n\n\\write18{rm}\x1b");
  EXPECT_EQ(out.find('\n'), std::string::npos);
  EXPECT_EQ(out.find('\r'), std::string::npos);
  EXPECT_EQ(out, "x \\textbackslash{}input\\{/etc/passwd\\}   \\textbackslash{}write18\\{rm\\} ");
  EXPECT_EQ(LatexText("\xff"), "?");
}

TEST(MarkdownText, PipesAndNewlinesCannotAddColumnsOrRows) {
  EXPECT_EQ(MarkdownText("a|b"), "a\\|b");
  EXPECT_EQ(MarkdownText("a\nb\r|"), "a b \\|");
  EXPECT_EQ(MarkdownText("<!-- x -->"), "\\<!-- x --\\>");
  EXPECT_EQ(MarkdownText("\\|"), "\\\\\\|");
  EXPECT_EQ(MarkdownText("&lt;"), "\\&lt;");
  EXPECT_EQ(MarkdownText("Delta 95% (CI)"), "Delta 95% (CI)");
}

TEST(CsvCell, FormulaStartsGetAQuoteNumbersStayNumbers) {
  EXPECT_EQ(CsvCell("=HYPERLINK(\"http://x\",\"y\")"),
            "\"'=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\"");
  EXPECT_EQ(CsvCell("=1+2"), "'=1+2");
  EXPECT_EQ(CsvCell("+cmd"), "'+cmd");
  EXPECT_EQ(CsvCell("-2+3"), "'-2+3");
  EXPECT_EQ(CsvCell("@SUM(A1)"), "'@SUM(A1)");
  EXPECT_EQ(CsvCell("\t=1"), "\"'\t=1\"");
  EXPECT_EQ(CsvCell("\r=1"), "'\\x0d=1");
  for (const char* number : {"-0.5", "+0.50", "-1", "1.5e-3", "-.5", "-2E+4", "-"}) {
    EXPECT_EQ(CsvCell(number), number);
  }
  EXPECT_EQ(CsvCell("left"), "left");
  EXPECT_EQ(CsvCell("0/2 [0.00, 0.66]"), "\"0/2 [0.00, 0.66]\"");
  EXPECT_EQ(CsvCell("a\nb"), "\"a\nb\"");
  EXPECT_EQ(CsvCell("\x1b[2J"), "\\x1b[2J");
}

TEST(IsPlainNumber, OnlyDecimalNumbers) {
  for (const char* yes : {"0", "-1", "+2.5", ".5", "5.", "1e3", "-1.5E-3"}) {
    EXPECT_TRUE(IsPlainNumber(yes)) << yes;
  }
  for (const char* no : {"", "-", "+", ".", "1e", "-1+2", "0x10", "inf", "-nan", "1 ", "1,5"}) {
    EXPECT_FALSE(IsPlainNumber(no)) << no;
  }
}

// The golden fixture with hostile stored text in every field a report shows.
ReportData HostileFixture() {
  ReportData d = testing::ReportFixture();
  d.title = "experiment 1 (x\n\\input{/etc/passwd}\n\\write18{rm -rf ~} | =1+2 \x1b[2J)";
  d.trials[0].placement = "=HYPERLINK(\"http://evil\",\"left\")";
  d.trials[1].placement = "a|b\n| 99 | forged |";
  d.trials[2].scorer = "\x1b[31mauto\x1b[0m";
  d.trials[3].scorer = "@SUM(1)\r\n\\input{x}";
  return d;
}

using testing::Golden;

struct HostileCase {
  const char* file;
  Format format;
  Section section;
};

void PrintTo(const HostileCase& c, std::ostream* os) { *os << c.file; }

class HostileGolden : public ::testing::TestWithParam<HostileCase> {};

TEST_P(HostileGolden, MatchesGoldenFile) {
  const HostileCase c = GetParam();
  const std::string actual = RenderReport(HostileFixture(), c.format, c.section);
  EXPECT_EQ(actual, Golden(c.file, actual)) << "regenerate with BC_UPDATE_GOLDEN=1 if intended";
}

INSTANTIATE_TEST_SUITE_P(
    Sinks, HostileGolden,
    ::testing::Values(HostileCase{"hostile_report.txt", Format::kTable, Section::kAll},
                      HostileCase{"hostile_report.md", Format::kMarkdown, Section::kAll},
                      HostileCase{"hostile_report.tex", Format::kLatex, Section::kAll},
                      HostileCase{"hostile_trials.txt", Format::kTable, Section::kTrials},
                      HostileCase{"hostile_trials.md", Format::kMarkdown, Section::kTrials},
                      HostileCase{"hostile_trials.csv", Format::kCsv, Section::kTrials},
                      HostileCase{"hostile_trials.tex", Format::kLatex, Section::kTrials}),
    [](const auto& info) {
      std::string n = info.param.file;
      for (char& ch : n) {
        if (ch == '.') ch = '_';
      }
      return n;
    });

bool HasControl(const std::string& s, bool allow_newline) {
  for (unsigned char c : s) {
    if ((c < 0x20 && !(allow_newline && c == '\n')) || c == 0x7f) return true;
  }
  return false;
}

TEST(HostileReport, NoSinkObeysStoredText) {
  const ReportData d = HostileFixture();
  for (Format f : {Format::kTable, Format::kMarkdown, Format::kCsv, Format::kLatex}) {
    for (Section s : {Section::kAll, Section::kTrials}) {
      const std::string out = RenderReport(d, f, s);
      EXPECT_FALSE(HasControl(out, true)) << out;
      if (f == Format::kCsv) continue;  // CSV keeps a quoted line break (checked below)
      std::istringstream lines(out);
      std::string line;
      while (std::getline(lines, line)) {
        // No stored text starts a line of its own (a live LaTeX command, a table row).
        EXPECT_NE(line.rfind("\\input", 0), 0u) << line;
        EXPECT_NE(line.rfind("\\write18", 0), 0u) << line;
        EXPECT_NE(line.rfind("| 99 |", 0), 0u) << line;
        if (f == Format::kLatex) {
          EXPECT_EQ(line.find("\\input{"), std::string::npos) << line;
        }
      }
    }
  }
  const std::string md = RenderReport(d, Format::kMarkdown, Section::kTrials);
  // Every row has the header's 11 columns: 12 unescaped bars.
  std::istringstream rows(md);
  std::string row;
  while (std::getline(rows, row)) {
    int bars = 0;
    for (std::size_t i = 0; i < row.size(); ++i)
      bars += row[i] == '|' && (i == 0 || row[i - 1] != '\\');
    EXPECT_EQ(bars, 12) << row;
  }
  const std::string csv = RenderReport(d, Format::kCsv, Section::kTrials);
  EXPECT_NE(csv.find(",\"'=HYPERLINK(\"\"http://evil\"\",\"\"left\"\")\","), std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",\"'@SUM(1)\\x0d\n\\input{x}\","), std::string::npos) << csv;
}

}  // namespace
}  // namespace bc::reports
