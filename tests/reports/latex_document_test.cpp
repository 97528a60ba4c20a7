// The exported LaTeX as an author uses it: every table of `report --format
// latex` (the ablation's too) and every pgfplots figure (one column and full width) input into a
// two-column, 10 pt paper with the IEEE text block (7.16 in, columns of
// 3.5 in), compiled with TeX Live's pdflatex (booktabs, pgfplots). The
// document must compile, and nothing may stick out of its column or page
// (an overfull box is a table or figure too wide for where it is put).
// Skipped where pdflatex is not installed (./bootstrap test installs it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "reports/figure.hpp"
#include "reports/format.hpp"
#include "tests/reports/fixture.hpp"

namespace bc::reports {
namespace {

bool HavePdflatex() { return std::system("command -v pdflatex > /dev/null 2>&1") == 0; }

void Put(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(LatexDocument, TablesAndFiguresCompileInAnIeeeSizedPaperAndFitTheirColumns) {
  if (!HavePdflatex()) GTEST_SKIP() << "pdflatex is not installed (texlive-latex-base)";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bc-latex-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const ReportData data = testing::FixtureWithCurves(12);
  std::string body;
  for (const char* section : {"all", "paper", "seeds", "reasons", "rule"}) {
    const std::string file = std::string("table-") + section + ".tex";
    Put(dir / file, RenderReport(data, Format::kLatex, *ParseSection(section)));
    body += "\\input{" + file + "}\n";
  }
  const std::vector<Table1Row> rows = BuildTable1(data);
  Put(dir / "table-ablation.tex",
      RenderAblation({{1, "bench:1", "human-like", "complete", 2, rows},
                      {2, "randomised", "scripted", "running", 2, rows}},
                     Format::kLatex));
  body += "\\input{table-ablation.tex}\n";
  for (const char* kind : {"mse", "success", "behaviour", "curves"}) {
    for (const FigureSize size : {FigureSize::kColumn, FigureSize::kPage}) {
      FigureOptions o;
      o.size = size;
      o.paper = std::string(kind) == "mse" || std::string(kind) == "success";
      const Figure f = BuildFigure(data, *ParseFigureKind(kind), o);
      const bool page = size == FigureSize::kPage;
      const std::string file = std::string("figure-") + kind + (page ? "-page" : "") + ".tex";
      Put(dir / file, RenderPgfplots(f));
      const std::string env = page ? "figure*" : "figure";
      body += "\\begin{" + env + "}[t]\n\\centering\n\\input{" + file + "}\n\\caption{" + kind +
              (page ? ", full width" : ", one column") + "}\n\\end{" + env + "}\n";
    }
  }
  Put(dir / "paper.tex",
      "\\documentclass[10pt,twocolumn]{article}\n"
      "\\usepackage[letterpaper,textwidth=7.16in,columnsep=0.16in,textheight=9.5in]{geometry}\n"
      "\\usepackage{booktabs}\n\\usepackage{graphicx}\n\\usepackage{pgfplots}\n\\pgfplotsset{"
      "compat=1.16}\n"
      "\\begin{document}\n" +
          body + "\\end{document}\n");
  const std::string cmd = "cd '" + dir.string() +
                          "' && pdflatex -interaction=nonstopmode -halt-on-error paper.tex "
                          "> pdflatex.out 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log_in(dir / "paper.log");
  std::stringstream log;
  log << log_in.rdbuf();
  ASSERT_EQ(rc, 0) << "pdflatex failed; the end of its log:\n"
                   << log.str().substr(log.str().size() > 3000 ? log.str().size() - 3000 : 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "paper.pdf"));
  // Overfull boxes of more than a point: something wider than its column or page.
  const std::regex overfull(R"(Overfull \\hbox \(([0-9.]+)pt too wide\)[^\n]*\n)");
  const std::string text = log.str();
  for (auto it = std::sregex_iterator(text.begin(), text.end(), overfull);
       it != std::sregex_iterator(); ++it) {
    EXPECT_LE(std::stod((*it)[1].str()), 1.0) << (*it)[0].str();
  }
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bc::reports
