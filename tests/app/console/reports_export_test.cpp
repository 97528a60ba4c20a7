// The Reports screen asks before it replaces a file, and the console's export
// goes through the station's one safe writer (never onto the open store).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/console/console_app.hpp"
#include "app/console/screens/screens.hpp"

namespace bc::app::console {
namespace {

namespace fs = std::filesystem;

template <class T>
const T* Find(const std::vector<Command>& out) {
  for (const Command& c : out) {
    if (const T* t = std::get_if<T>(&c)) return t;
  }
  return nullptr;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

StationSnapshot WithModel() {
  StationSnapshot s;
  s.models = {{1, ActionRep::kDelta, 2, 1e-3, {0, 0}, {}}};
  return s;
}

TEST(ReportsExport, AnEmptyTableIsNotExported) {
  ReportsScreen r;
  StationSnapshot s;  // no models, no trials
  std::vector<Command> out;
  EXPECT_EQ(Dispatch(r, Action::kExport, s, out).kind, KeyResult::kChanged);
  EXPECT_EQ(Find<cmd::Export>(out), nullptr);
  ASSERT_NE(Find<cmd::Notice>(out), nullptr);
  EXPECT_EQ(Find<cmd::Notice>(out)->text, "nothing to export: no models or trials yet");
  EXPECT_TRUE(Has(r.Draw(s).Text(), "nothing to export")) << r.Draw(s).Text();
}

TEST(ReportsExport, ThePathIsUnderExportsNamedAfterTheStoreAndTable) {
  ReportsScreen r;
  StationSnapshot s = WithModel();
  s.export_name = "station";
  EXPECT_EQ(r.path(s), "exports/station-table1.csv");
  std::vector<Command> out;
  r.HandleKey(Action::kValueUp, s, out);
  EXPECT_EQ(r.path(s), "exports/station-table1.tex");
  EXPECT_TRUE(Has(r.Draw(s).Text(), "exports/station-table1.tex")) << r.Draw(s).Text();
  EXPECT_EQ(ReportsScreen::ExportPaths("station").size(), 3u);
}

TEST(ReportsExport, ANewFileIsExportedAtOnce) {
  ReportsScreen r;
  StationSnapshot s = WithModel();
  s.existing_exports = {"exports/table1.tex"};  // another format's file
  std::vector<Command> out;
  r.HandleKey(Action::kExport, s, out);
  ASSERT_NE(Find<cmd::Export>(out), nullptr);
  EXPECT_EQ(Find<cmd::Export>(out)->path, "exports/table1.csv");
  EXPECT_FALSE(Find<cmd::Export>(out)->replace);
  EXPECT_FALSE(Has(r.Draw(s).Text(), "replace"));
}

TEST(ReportsExport, AnExistingFileIsAskedAboutByTheConsoleNotTheScreen) {
  ReportsScreen r;
  StationSnapshot s = WithModel();
  s.existing_exports = {"exports/table1.csv"};
  std::vector<Command> out;
  EXPECT_EQ(r.HandleKey(Action::kExport, s, out).kind, KeyResult::kChanged);
  EXPECT_EQ(Find<cmd::Export>(out), nullptr);
  const cmd::Ask* ask = Find<cmd::Ask>(out);
  ASSERT_NE(ask, nullptr);
  EXPECT_EQ(ask->question.kind, Question::Kind::kReplaceExport);
  EXPECT_EQ(ask->question.text, "replace exports/table1.csv? y/n");
  ASSERT_TRUE(ask->question.replace_with.has_value());
  EXPECT_EQ(ask->question.replace_with->path, "exports/table1.csv");
  EXPECT_TRUE(ask->question.replace_with->replace);
  // The screen holds no question of its own: with none open it draws none.
  EXPECT_FALSE(Has(r.Draw(s).Text(), "replace"));
  // Open, it is on the console's modal line: the screen says how to answer,
  // not the question again (it was drawn twice).
  s.question = ask->question;
  EXPECT_FALSE(Has(r.Draw(s).Text(), "replace exports/table1.csv?")) << r.Draw(s).Text();
  EXPECT_TRUE(Has(r.Draw(s).Text(), "y replaces it")) << r.Draw(s).Text();
}

TEST(ReportsExport, YAndNAreNotReportsKeys) {
  // y and n answer the console's open question, whatever the screen.
  EXPECT_EQ(MapKey(ScreenId::kReports, 'y'), std::nullopt);
  EXPECT_EQ(MapKey(ScreenId::kReports, 'n'), std::nullopt);
  EXPECT_EQ(MapKey(ScreenId::kTrials, 'y'), Action::kScoreSuccess);
}

/// A console on the simulated arm, run in its own folder (exports go to the working folder).
class ConsoleExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("bc-console-export-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    old_cwd_ = fs::current_path();
    fs::current_path(dir_);
  }
  void TearDown() override {
    fs::current_path(old_cwd_);
    fs::remove_all(dir_);
  }
  static void Export(ConsoleApp& app) {
    app.Refresh();
    app.HandleKey('5');
    app.Refresh();
    app.HandleKey(kKeyEnter);
    app.Refresh();
  }
  fs::path dir_, old_cwd_;
};

/// A store holding one model, so Table I is not empty.
void SeedModel(const std::string& db_path) {
  db::Store store(db_path);
  store.InsertModel(ModelRecord{});
}

TEST_F(ConsoleExport, AsksBeforeReplacingAndReplacesOnYes) {
  fs::create_directories("exports");
  std::ofstream("exports/station-table1.csv") << "my notes\n";
  ConsoleOptions o;
  o.db_path = (dir_ / "station.db").string();
  SeedModel(o.db_path);
  ConsoleApp app(std::move(o));
  Export(app);
  EXPECT_EQ(app.KeyLine(80, 2).front().Text(), "replace exports/station-table1.csv? y/n");
  app.HandleKey('n');
  app.Refresh();
  EXPECT_EQ(Slurp("exports/station-table1.csv"), "my notes\n");
  // n says what it kept, in the screen's text.
  EXPECT_EQ(app.snapshot().notice, "export cancelled: kept exports/station-table1.csv");
  EXPECT_TRUE(Has(app.Draw().Text(), "export cancelled: kept exports/station-table1.csv"));
  app.HandleKey(kKeyEnter);
  app.Refresh();
  app.HandleKey('y');
  app.Refresh();
  EXPECT_TRUE(Has(app.snapshot().notice, "wrote ")) << app.snapshot().notice;
  EXPECT_NE(Slurp("exports/station-table1.csv"), "my notes\n");
  app.Shutdown();
  for (const auto& e : fs::directory_iterator(dir_ / "exports")) {
    EXPECT_NE(e.path().extension(), ".tmp");
  }
}

TEST_F(ConsoleExport, MakesTheExportsFolderAndNeverTouchesTheStore) {
  ConsoleOptions o;
  o.db_path = "table1.csv";  // a store that bears an export's old name
  SeedModel(o.db_path);
  ConsoleApp app(std::move(o));
  Export(app);
  EXPECT_TRUE(Has(app.snapshot().notice, "wrote ")) << app.snapshot().notice;
  EXPECT_TRUE(fs::is_regular_file("exports/table1-table1.csv"));
  EXPECT_EQ(Slurp("table1.csv").substr(0, 15), "SQLite format 3");
  app.Shutdown();
}

}  // namespace
}  // namespace bc::app::console
