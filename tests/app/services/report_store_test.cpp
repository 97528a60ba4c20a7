// The report read back from a store: the fixture experiment written through
// the store API renders byte-for-byte as the golden files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/services/report_data.hpp"
#include "engine/trial_rules.hpp"
#include "reports/format.hpp"
#include "tests/reports/fixture.hpp"
#include "tests/test_paths.hpp"

namespace bc::app {
namespace {

std::string ReadGolden(const std::string& name) {
  std::ifstream in(std::string(bc::testing::TestDataDir()) + "/reports/" + name, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ReportFromStore, FixtureStoreRendersTheGoldenFiles) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("bc-report-store-" + std::to_string(::getpid()) + ".db"))
                               .string();
  std::filesystem::remove(path);
  const reports::ReportData fixture = reports::testing::ReportFixture();
  {
    db::Store store(path);
    ExperimentRecord e;
    e.name = "fixture";
    e.status = "complete";
    e.config_json = "{}";
    ASSERT_EQ(store.CreateExperiment(e), 1);
    std::vector<std::int64_t> demo_ids;
    for (int i = 0; i < 4; ++i) {
      DemoInfo d;
      d.placement = i % 2 ? "right" : "left";
      d.offset = i % 2 ? 1.0 : -1.0;
      auto w = store.BeginDemo(d);
      demo_ids.push_back(w->id());
      d.status = DemoStatus::kComplete;
      ASSERT_TRUE(w->Finish(d).ok());
    }
    for (ModelRecord m : fixture.models) {
      const std::size_t n = m.train_demo_ids.size();
      m.train_demo_ids.assign(demo_ids.begin(), demo_ids.begin() + n);
      m.experiment_id = 1;
      ASSERT_EQ(store.InsertModel(m), m.id);
    }
    for (TrialInfo t : fixture.trials) {
      t.experiment_id = 1;
      auto w = store.BeginTrial(t);
      ASSERT_EQ(w->id(), t.id);
      TrialStep last;
      last.truth =
          GroundTruth{kImageCentrePx + fixture.final_centre_dx.at(t.id), 32.0, 1.0, std::nullopt};
      ASSERT_TRUE(w->AppendStep(last).ok());
      ASSERT_TRUE(w->Finish(t).ok());
    }
  }
  db::Store store = db::Store::OpenExisting(path);
  const reports::ReportData loaded = LoadReportData(store, 1);
  EXPECT_EQ(reports::RenderReport(loaded, reports::Format::kTable), ReadGolden("report.txt"));
  EXPECT_EQ(reports::RenderReport(loaded, reports::Format::kLatex), ReadGolden("report.tex"));
  EXPECT_EQ(reports::RenderReport(loaded, reports::Format::kMarkdown), ReadGolden("report.md"));
  EXPECT_EQ(reports::RenderReport(loaded, reports::Format::kCsv, reports::Section::kTrials),
            ReadGolden("trials.csv"));
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path + ext);
}

}  // namespace
}  // namespace bc::app
