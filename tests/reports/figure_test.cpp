#include "reports/figure.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "tests/reports/fixture.hpp"
#include "tests/reports/golden.hpp"

namespace bc::reports {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using testing::Golden;

struct Case {
  const char* file;
  FigureKind kind;
  bool paper;
  std::vector<std::int64_t> models;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

class FigureGolden : public ::testing::TestWithParam<Case> {};

TEST_P(FigureGolden, PgfplotsMatchesGoldenFile) {
  const Case& c = GetParam();
  FigureOptions o;
  o.paper = c.paper;
  o.models = c.models;
  const std::string actual = RenderPgfplots(BuildFigure(testing::FixtureWithCurves(), c.kind, o));
  EXPECT_EQ(actual, Golden(c.file, actual)) << "regenerate with BC_UPDATE_GOLDEN=1 if intended";
  EXPECT_EQ(actual.rfind("% ", 0), 0u) << "starts with the caption comment";
  EXPECT_NE(actual.find("\\begin{tikzpicture}"), std::string::npos);
  EXPECT_NE(actual.find("\\end{tikzpicture}\n"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, FigureGolden,
    ::testing::Values(Case{"figure_mse.tex", FigureKind::kMse, false, {}},
                      Case{"figure_mse_paper.tex", FigureKind::kMse, true, {}},
                      Case{"figure_success.tex", FigureKind::kSuccess, false, {}},
                      Case{"figure_success_paper.tex", FigureKind::kSuccess, true, {}},
                      Case{"figure_behaviour.tex", FigureKind::kBehaviour, false, {}},
                      Case{"figure_curves.tex", FigureKind::kCurves, false, {3, 5}}),
    [](const auto& info) {
      std::string n = info.param.file;
      for (char& ch : n) {
        if (ch == '.') ch = '_';
      }
      return n;
    });

// The bars are the interval over training runs and trials; for delta@4's two
// models, 4/4 in all, that is Wilson's (nothing to redraw).
TEST(Figure, SuccessBarsAreTheIntervalOverRunsAndTrialsOnALog2Axis) {
  const std::string t = RenderPgfplots(
      BuildFigure(testing::FixtureWithCurves(), FigureKind::kSuccess, FigureOptions{}));
  EXPECT_NE(t.find("xmode=log, log basis x=2"), std::string::npos);
  EXPECT_NE(t.find("error bars/.cd, y dir=both, y explicit"), std::string::npos);
  EXPECT_NE(t.find("10 scored trials"), std::string::npos) << t;
  // delta@4: 4/4 with the Wilson interval [0.51, 1]: no bar above 1.
  const SuccessCount four{4, 4};
  EXPECT_NE(t.find("(4,1.0000) += (0,0.0000) -= (0," +
                   [&] {
                     char b[16];
                     std::snprintf(b, sizeof b, "%.4f", 1.0 - four.WilsonLow());
                     return std::string(b);
                   }() +
                   ")"),
            std::string::npos)
      << t;
}

TEST(Figure, RefusesWhatItCannotDraw) {
  ReportData empty;
  EXPECT_THROW(BuildFigure(empty, FigureKind::kMse), FigureError);
  EXPECT_THROW(BuildFigure(empty, FigureKind::kSuccess), FigureError);
  EXPECT_THROW(BuildFigure(empty, FigureKind::kBehaviour), FigureError);
  EXPECT_THROW(BuildFigure(empty, FigureKind::kCurves), FigureError);
  // The fixture's models keep no curve; an unknown model is named.
  EXPECT_THROW(BuildFigure(testing::ReportFixture(), FigureKind::kCurves), FigureError);
  FigureOptions o;
  o.models = {99};
  try {
    BuildFigure(testing::FixtureWithCurves(), FigureKind::kCurves, o);
    ADD_FAILURE() << "no error";
  } catch (const FigureError& e) {
    EXPECT_NE(std::string(e.what()).find("model 99"), std::string::npos) << e.what();
  }
}

TEST(Figure, StoredTitleCannotEndTheCaptionComment) {
  ReportData d = testing::FixtureWithCurves();
  d.title = "evil\n\\end{tikzpicture}";
  const std::string t = RenderPgfplots(BuildFigure(d, FigureKind::kMse));
  EXPECT_EQ(t.find("evil\n"), std::string::npos);
  EXPECT_EQ(t.find("\\end{tikzpicture}"), t.rfind("\\end{tikzpicture}"));
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("bc-figure-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

/// Replaces &#xHH; and &#DD; character references by their (ASCII) characters.
std::string DecodeCharRefs(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 2, "&#") == 0) {
      const std::size_t end = s.find(';', i);
      if (end != std::string::npos) {
        const bool hex = s[i + 2] == 'x';
        const long v =
            std::strtol(s.substr(i + (hex ? 3 : 2), end - i).c_str(), nullptr, hex ? 16 : 10);
        if (v > 0 && v < 128) {
          out += static_cast<char>(v);
          i = end;
          continue;
        }
      }
    }
    out += s[i];
  }
  return out;
}

/// A small XML well-formedness check: declarations, comments, and every
/// start tag closed by its own end tag in order; quoted attributes.
bool WellFormedXml(const std::string& s, std::string* why) {
  std::vector<std::string> open;
  std::size_t i = 0;
  bool root_seen = false;
  while ((i = s.find('<', i)) != std::string::npos) {
    if (s.compare(i, 4, "<!--") == 0) {
      i = s.find("-->", i);
      if (i == std::string::npos) return *why = "unclosed comment", false;
      continue;
    }
    if (s.compare(i, 2, "<?") == 0 || s.compare(i, 2, "<!") == 0) {
      i = s.find('>', i);
      if (i == std::string::npos) return *why = "unclosed declaration", false;
      continue;
    }
    // Find the tag's end outside quotes.
    std::size_t j = i + 1;
    char quote = 0;
    for (; j < s.size(); ++j) {
      if (quote) {
        if (s[j] == quote) quote = 0;
      } else if (s[j] == '"' || s[j] == '\'') {
        quote = s[j];
      } else if (s[j] == '<') {
        return *why = "'<' inside a tag at " + std::to_string(j), false;
      } else if (s[j] == '>') {
        break;
      }
    }
    if (j >= s.size()) return *why = "unclosed tag", false;
    const std::string tag = s.substr(i + 1, j - i - 1);
    const bool closing = !tag.empty() && tag[0] == '/';
    const bool self = !tag.empty() && tag.back() == '/';
    std::string name = tag.substr(closing ? 1 : 0);
    name = name.substr(0, name.find_first_of(" \t\r\n/"));
    if (name.empty()) return *why = "empty tag name", false;
    if (closing) {
      if (open.empty() || open.back() != name) return *why = "mismatched </" + name + ">", false;
      open.pop_back();
    } else if (!self) {
      if (open.empty() && root_seen) return *why = "two root elements", false;
      open.push_back(name);
      root_seen = true;
    }
    i = j + 1;
  }
  if (!open.empty()) return *why = "unclosed <" + open.back() + ">", false;
  return root_seen || (*why = "no element", false);
}

TEST(FigurePlot, SvgIsWellFormedXmlWithTheAxisLabels) {
  const std::string path = TempPath("success.svg");
  PlotFigure(BuildFigure(testing::FixtureWithCurves(), FigureKind::kSuccess), FigureFormat::kSvg,
             path);
  const std::string svg = Slurp(path);
  std::filesystem::remove(path);
  std::string why;
  EXPECT_TRUE(WellFormedXml(svg, &why)) << why;
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  const std::string text = DecodeCharRefs(svg);
  EXPECT_NE(text.find("Demo count"), std::string::npos);
  EXPECT_NE(text.find("Success rate (k/n)"), std::string::npos);
  EXPECT_NE(text.find("position"), std::string::npos) << "legend";
}

TEST(FigurePlot, PngHasTheSignatureAndASensibleSize) {
  for (FigureKind kind : {FigureKind::kMse, FigureKind::kBehaviour, FigureKind::kCurves}) {
    const std::string path = TempPath("figure.png");
    PlotFigure(BuildFigure(testing::FixtureWithCurves(), kind), FigureFormat::kPng, path);
    const std::string png = Slurp(path);
    std::filesystem::remove(path);
    ASSERT_GT(png.size(), 24u);
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    auto be32 = [&](std::size_t at) {
      std::uint32_t v = 0;
      for (std::size_t k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(png[at + k]);
      return v;
    };
    EXPECT_EQ(png.substr(12, 4), "IHDR");
    EXPECT_GE(be32(16), 600u);  // width
    EXPECT_LE(be32(16), 4000u);
    EXPECT_GE(be32(20), 400u);  // height
    EXPECT_LE(be32(20), 4000u);
    EXPECT_GT(png.size(), 5000u) << "a drawn figure, not a blank page";
    EXPECT_LT(png.size(), 2000000u);
  }
}

TEST(FigurePlot, PgfplotsIsNotAPlotDevice) {
  EXPECT_THROW(PlotFigure(BuildFigure(testing::FixtureWithCurves(), FigureKind::kMse),
                          FigureFormat::kPgfplots, TempPath("x")),
               FigureError);
}

}  // namespace
}  // namespace bc::reports
