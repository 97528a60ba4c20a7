#pragma once
// Runs the real bcstation binary (BC_BINARY) for end-to-end CLI tests, and a
// scratch folder per test.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace bc::testing {

struct RunResult {
  int code = 0;
  std::string out;  ///< stdout and stderr together
};

/// `bcstation ARGS` through the shell; ARGS is pasted as typed.
inline RunResult Bcstation(const std::string& args) {
  const std::string cmd = std::string(BC_BINARY) + " " + args + " 2>&1 </dev/null";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

/// A fresh folder under the temp dir with a store path in it.
class CliFixture : public ::testing::Test {
 protected:
  explicit CliFixture(std::string tag) : tag_(std::move(tag)) {}
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("bc-" + tag_ + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    db_ = (dir_ / "store.db").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string tag_;
  std::filesystem::path dir_;
  std::string db_;
};

}  // namespace bc::testing
