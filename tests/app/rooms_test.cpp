// The house plan (README "How it is built"), checked on the source tree: the
// layers include only downward, app/'s rooms only along their arrows, and no
// file in app/ grows past 600 lines.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "tests/test_paths.hpp"

namespace bc::testing {
namespace {

namespace fs = std::filesystem;

fs::path SourceRoot() { return fs::path(TestDataDir()).parent_path().parent_path(); }

/// "engine", "db", ... or, inside app/, "app/<room>" ("app/main.cpp" for main).
std::string RoomOf(const std::string& relative) {
  const std::size_t slash = relative.find('/');
  if (slash == std::string::npos) return relative;
  const std::string top = relative.substr(0, slash);
  if (top != "app") return top;
  const std::size_t next = relative.find('/', slash + 1);
  return next == std::string::npos ? relative : relative.substr(0, next);
}

/// Each room and the rooms it may include besides itself.
const std::map<std::string, std::set<std::string>>& Arrows() {
  static const std::set<std::string> below_app = {"engine", "db", "drivers", "formats",
                                                  "reports"};
  static const std::map<std::string, std::set<std::string>> arrows = [] {
    std::map<std::string, std::set<std::string>> a = {
        {"engine", {}},
        {"db", {"engine"}},
        {"drivers", {"engine"}},
        {"formats", {"engine"}},
        {"reports", {"engine"}},
        {"app/common", {}},
        {"app/services", {"app/common"}},
        {"app/dataset", {"app/common", "app/services"}},
        {"app/sweep", {"app/common", "app/services"}},
        {"app/bench", {"app/common", "app/services", "app/dataset", "app/sweep"}},
        {"app/console", {"app/common", "app/services", "app/sweep"}},
        {"app/cli",
         {"app/common", "app/services", "app/dataset", "app/sweep", "app/bench", "app/console"}},
        {"app/main.cpp", {"app/cli"}},
    };
    for (auto& [room, to] : a) {
      if (room.rfind("app/", 0) == 0) to.insert(below_app.begin(), below_app.end());
    }
    return a;
  }();
  return arrows;
}

std::vector<fs::path> Sources() {
  std::vector<fs::path> out;
  for (const char* layer : {"engine", "db", "drivers", "formats", "reports", "app"}) {
    for (const auto& e : fs::recursive_directory_iterator(SourceRoot() / layer)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".cpp" || ext == ".hpp")) out.push_back(e.path());
    }
  }
  return out;
}

TEST(Rooms, EveryIncludeFollowsAnArrow) {
  const std::regex include(R"re(^#include "([^"]+)")re");
  int files = 0;
  for (const fs::path& file : Sources()) {
    const std::string from = RoomOf(fs::relative(file, SourceRoot()).generic_string());
    const auto allowed = Arrows().find(from);
    ASSERT_NE(allowed, Arrows().end()) << file << " is in no room of the plan (" << from << ")";
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
      std::smatch m;
      if (!std::regex_search(line, m, include)) continue;
      const std::string to = RoomOf(m[1].str());
      EXPECT_TRUE(to == from || allowed->second.count(to) != 0)
          << fs::relative(file, SourceRoot()).generic_string() << " includes " << m[1].str()
          << ": " << from << " -> " << to << " is not an arrow of the plan";
    }
    ++files;
  }
  EXPECT_GT(files, 100);
}

TEST(Rooms, NoFileInAppIsOver600Lines) {
  for (const fs::path& file : Sources()) {
    const std::string relative = fs::relative(file, SourceRoot()).generic_string();
    if (relative.rfind("app/", 0) != 0) continue;
    std::ifstream in(file);
    int lines = 0;
    for (std::string line; std::getline(in, line);) ++lines;
    EXPECT_LE(lines, 600) << relative << ": split it by what it holds";
  }
}

}  // namespace
}  // namespace bc::testing
