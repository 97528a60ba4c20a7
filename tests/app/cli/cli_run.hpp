#pragma once
// Runs the real bcstation binary (bc::testing::BinaryPath()) for end-to-end CLI tests, and a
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

#include "tests/test_paths.hpp"

namespace bc::testing {

struct RunResult {
  int code = 0;
  std::string out;  ///< stdout and stderr together
};

/// Everything a popen'd pipe writes until it closes (the caller pcloses it).
inline std::string ReadAll(FILE* p) {
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  return out;
}

/// `sh -c COMMAND` (popen), pasted as typed: its output and exit code (-1 if killed).
inline RunResult RunShell(const std::string& command) {
  RunResult r;
  FILE* p = popen(command.c_str(), "r");
  r.out = ReadAll(p);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// `PREFIX BINARY ARGS 2>&1` through the shell, stdin left as the test's own;
/// PREFIX and ARGS are pasted as typed.
inline RunResult RunBinary(const std::string& binary, const std::string& args,
                           const std::string& prefix = "") {
  return RunShell(prefix + binary + " " + args + " 2>&1");
}

/// `bcstation ARGS` through the shell; ARGS is pasted as typed.
inline RunResult Bcstation(const std::string& args) {
  return RunShell(std::string(bc::testing::BinaryPath()) + " " + args + " 2>&1 </dev/null");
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

/// `bc-TAG-PID` under the temp dir, emptied and made afresh.
inline std::filesystem::path FreshTempFolder(const std::string& tag) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bc-" + tag + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// A fresh folder under the temp dir with a store path in it.
class CliFixture : public ::testing::Test {
 protected:
  explicit CliFixture(std::string tag) : tag_(std::move(tag)) {}
  void SetUp() override {
    dir_ = FreshTempFolder(tag_);
    db_ = (dir_ / "store.db").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string tag_;
  std::filesystem::path dir_;
  std::string db_;
};

}  // namespace bc::testing
