// Stored text printed by the binary: a placement, fault, scorer or experiment
// name written into the store by another program reaches the terminal, a
// LaTeX file, Markdown or CSV only as inert, visible text.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::app {
namespace {

using bc::testing::Bcstation;
using bc::testing::RunResult;

constexpr const char* kClear = "\x1b[2J";           // clear screen
constexpr const char* kTitle = "\x1b]0;owned\x07";  // set the terminal's title

class CliEscape : public bc::testing::CliFixture {
 protected:
  CliEscape() : CliFixture("cli-escape") {}

  /// A store with one model and one ordinary trial (made by the binary), then
  /// a demo, an experiment and a trial whose text fields are hostile.
  void MakeHostileStore() {
    ASSERT_EQ(Bcstation("collect --sim --count 4 --quiet --db " + db_).code, 0);
    ASSERT_EQ(
        Bcstation("train --rep delta --demos 2 --epochs 1 --min-steps 5 --quiet --db " + db_).code,
        0);
    db::Store store(db_);
    DemoInfo demo;
    demo.placement = std::string(kClear) + "left";
    demo.offset = -1.0;
    demo.driver = std::string("sim") + kTitle;
    demo.started_ms = 1;
    auto writer = store.BeginDemo(demo);
    DemoInfo done = demo;
    done.status = DemoStatus::kCutShort;
    done.ended_ms = 2;
    done.fault = std::string("servo ") + kClear + "\r\nhealthy";
    ASSERT_TRUE(writer->Finish(done));
    demo_id_ = writer->id();
    writer.reset();

    ExperimentRecord e;
    e.name = "x\n\\input{/etc/passwd}\n\\write18{touch /tmp/owned} | =1+2 ";
    e.name += kClear;
    e.config_json = "{}";
    e.status = "complete";
    e.created_ms = 1;
    experiment_id_ = store.CreateExperiment(e);

    TrialInfo t;
    t.model_id = 1;
    t.experiment_id = experiment_id_;
    t.placement = "=HYPERLINK(\"http://evil\",\"left\")|\n| 9 |";
    t.offset = -1.0;
    t.driver = "sim";
    t.started_ms = 1;
    t.seed = 7;
    auto tw = store.BeginTrial(t);
    TrialInfo end = t;
    end.ended_ms = 2;
    end.outcome = TrialOutcome::kFailure;
    end.reason = FailureReason::kNoClosure;
    end.scorer = std::string(kClear) + "auto";
    end.fault = std::string("cam ") + kTitle;
    ASSERT_TRUE(tw->Finish(end));
    trial_id_ = tw->id();
  }

  std::string Run(const std::string& args) {
    const RunResult r = Bcstation(args + " --db " + db_);
    EXPECT_EQ(r.code == 0 || args.rfind("db check", 0) == 0, true) << args << ": " << r.out;
    return r.out;
  }

  std::int64_t demo_id_ = 0, experiment_id_ = 0, trial_id_ = 0;
};

bool HasTerminalControl(const std::string& s) {
  for (unsigned char c : s) {
    if ((c < 0x20 && c != '\n') || c == 0x7f) return true;
  }
  return false;
}

TEST_F(CliEscape, StoredTextReachesTheTerminalAsVisibleEscapes) {
  MakeHostileStore();
  const std::string id = std::to_string(demo_id_);
  const std::string trial = std::to_string(trial_id_);
  const std::string exp = std::to_string(experiment_id_);
  const std::vector<std::string> commands = {
      std::string("demos list"),
      "demos show " + id,
      "models list",
      "trials list",
      "trials list --experiment " + exp,
      "trials show " + trial,
      "db check",
      "report --experiment " + exp,
      "report --experiment " + exp + " --table trials",
      "report --experiment " + exp + " --format markdown",
      "report --experiment " + exp + " --format latex",
      "report --experiment " + exp + " --format latex --table trials",
      "report --table trials --all",
      "report --format markdown --table trials --all",
      "report --format latex --table trials --all",
      "report --format csv --table trials --all"};
  for (const std::string& args : commands) {
    const std::string out = Run(args);
    EXPECT_FALSE(HasTerminalControl(out)) << args << ":\n" << out;
  }
  EXPECT_NE(Run("demos list").find("\\x1b[2Jleft"), std::string::npos);
  const std::string show = Run("demos show " + id);
  EXPECT_NE(show.find("driver sim\\x1b]0;owned\\x07"), std::string::npos) << show;
  EXPECT_NE(show.find("fault: servo \\x1b[2J\\x0d\\x0ahealthy"), std::string::npos) << show;
  EXPECT_NE(Run("db check").find("(servo \\x1b[2J\\x0d\\x0ahealthy)"), std::string::npos);
  EXPECT_NE(Run("trials show " + trial).find("(scored \\x1b[2Jauto)"), std::string::npos);
  EXPECT_NE(Run("trials list").find("\\x1b[2Jauto"), std::string::npos);
  EXPECT_NE(Run("report --table trials --all").find("\\x1b[2Jauto"), std::string::npos);
}

TEST_F(CliEscape, ExperimentNameCannotInjectLatexLines) {
  MakeHostileStore();
  const std::string tex = (dir_ / "report.tex").string();
  ASSERT_EQ(Bcstation("report --experiment " + std::to_string(experiment_id_) +
                      " --format latex -o " + tex + " --db " + db_)
                .code,
            0);
  const std::string latex = bc::testing::Slurp(tex);
  std::istringstream lines(latex);
  std::string line;
  int comments = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(line.find("\\input{"), std::string::npos) << line;
    EXPECT_EQ(line.find("\\write18{"), std::string::npos) << line;
    comments += line.rfind("% experiment", 0) == 0;
  }
  EXPECT_EQ(comments, 1) << latex;
  EXPECT_NE(latex.find("% experiment " + std::to_string(experiment_id_) +
                       " (x \\textbackslash{}input\\{/etc/passwd\\} "),
            std::string::npos)
      << latex;
}

TEST_F(CliEscape, CsvAndMarkdownKeepHostileTextInItsCell) {
  MakeHostileStore();
  // The whole store's report: the hostile trial belongs to no counted cell.
  const std::string csv = Run("report --format csv --table trials --all");
  EXPECT_NE(csv.find(",\"'=HYPERLINK(\"\"http://evil\"\",\"\"left\"\")|\n| 9 |\","),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",\\x1b[2Jauto,"), std::string::npos) << csv;
  const std::string md = Run("report --format markdown --table trials --all");
  std::istringstream rows(md);
  std::string row;
  int n = 0;
  while (std::getline(rows, row)) {
    int bars = 0;
    for (std::size_t i = 0; i < row.size(); ++i) {
      bars += row[i] == '|' && (i == 0 || row[i - 1] != '\\');
    }
    EXPECT_EQ(bars, 12) << row;  // 11 columns, however the placement reads
    ++n;
  }
  EXPECT_EQ(n, 3) << md;  // header, rule, the one trial of the experiment
}

}  // namespace
}  // namespace bc::app
