#pragma once
// The golden files of the report tests (tests/data/reports/): the stored
// text, rewritten from `actual` first when BC_UPDATE_GOLDEN is set.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/test_paths.hpp"

namespace bc::reports::testing {

inline std::string Golden(const std::string& name, const std::string& actual) {
  const std::string path = std::string(bc::testing::TestDataDir()) + "/reports/" + name;
  if (std::getenv("BC_UPDATE_GOLDEN") != nullptr) {
    std::ofstream(path, std::ios::binary) << actual;
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace bc::reports::testing
