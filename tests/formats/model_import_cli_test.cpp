// `bcstation model import` on hostile files, through the real binary: a
// non-zero exit, one line naming the problem, the store byte-for-byte
// unchanged, and a refusal that costs little memory whatever the file claims.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "tests/app/cli/cli_run.hpp"
#include "tests/formats/crafted_models.hpp"
#include "tests/test_paths.hpp"

namespace bc::formats {
namespace {

// BC_TEST_BCSTATION runs these against another build (e.g. an older one).
std::string Binary() {
  const char* other = std::getenv("BC_TEST_BCSTATION");
  return other != nullptr ? other : bc::testing::BinaryPath();
}

using bc::testing::Lines;
using bc::testing::RunResult;
using bc::testing::Slurp;

RunResult Bcstation(const std::string& args) { return bc::testing::RunBinary(Binary(), args); }

// Peak resident memory of one run, KiB (wait4 reports the child's ru_maxrss).
long PeakKib(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  const std::string bin = Binary();
  argv.push_back(const_cast<char*>(bin.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  if (pid < 0 || ::wait4(pid, &status, 0, &ru) != pid) return -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) == 0) return -1;  // must be a refusal
  return ru.ru_maxrss;
}

class ModelImportCli : public bc::testing::CliFixture {
 protected:
  ModelImportCli() : CliFixture("import-cli") {}
  std::string Write(const std::string& name, const std::vector<std::uint8_t>& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return path;
  }
  // A store holding one model, imported from the good file.
  void ImportGood() {
    const RunResult r =
        Bcstation("model import " + Write("good.safetensors", testing::Join(testing::Good())) +
                  " --db " + db_);
    ASSERT_EQ(r.code, 0) << r.out;
    ASSERT_NE(r.out.find("as model 1 (position, H=7)"), std::string::npos) << r.out;
  }
  void ExpectRefused(const std::string& args, const std::string& says) {
    const std::string before = Slurp(db_);
    const RunResult r = Bcstation(args + " --db " + db_);
    EXPECT_NE(r.code, 0) << args << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << args << ": " << r.out;
    EXPECT_TRUE(Slurp(db_) == before) << args << " changed the store";
  }
};

TEST_F(ModelImportCli, EveryCraftedFileIsRefusedAndTheStoreIsUnchanged) {
  ImportGood();
  // The tester's probes (every case is refused in model_file_test.cpp).
  const std::set<std::string> probes = {"header_claims_4GB",  "non_json_header",
                                        "duplicate_keys",     "lstm_0x10000",
                                        "zero_width_network", "overlapping_offsets",
                                        "history_100000",     "batch_minus_1",
                                        "epochs_minus_1",     "lr_nan",
                                        "norm_std_1e-300",    "no_bc_metadata"};
  for (const auto& c : testing::CraftedCases()) {
    if (probes.count(c.name) == 0) continue;
    ExpectRefused("model import " + Write(c.name + ".safetensors", c.bytes()), c.says);
  }
  ExpectRefused("model import /dev/zero", "/dev/zero: a character device, not a regular file");
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  ExpectRefused("model import " + (dir_ / "fifo").string(), "a FIFO, not a regular file");
  ExpectRefused("model import " + dir_.string(), "directory");
  EXPECT_NE(Bcstation("models list --db " + db_).out.find("    1  position"), std::string::npos);
}

TEST_F(ModelImportCli, APlainStateDictImportsOnlyWithRepHistoryAndNormalisationSaid) {
  ImportGood();
  testing::Parts p = testing::Good();
  p.header["__metadata__"] = {{"format", "pt"}};
  const std::string plain = Write("plain.safetensors", testing::Join(p));
  ExpectRefused("model import " + plain, "no bc.rep metadata");
  ExpectRefused("model import " + plain + " --rep delta", "no bc.history metadata");
  ExpectRefused("model import " + plain + " --rep delta --history 9",
                "give --norm-identity or --norm-json FILE");
  std::ofstream(dir_ / "norm.json") << R"({"mean": [0,0,0,0,0,0], "std": [1,1,1,1,1,0]})";
  ExpectRefused("model import " + plain + " --rep delta --history 9 --norm-json " +
                    (dir_ / "norm.json").string(),
                "std of gripper = 0 is outside");
  ExpectRefused("model import " + (dir_ / "good.safetensors").string() + " --rep delta",
                "the file records bc.rep");
  const RunResult ok =
      Bcstation("model import " + plain + " --rep delta --history 9 --norm-identity --db " + db_);
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("as model 2 (delta, H=9)"), std::string::npos) << ok.out;
}

TEST_F(ModelImportCli, RefusingAFileCostsLittleMemoryWhateverItClaims) {
  ImportGood();
  // The binary's own floor: a refusal by the option parser (no such file).
  const long baseline = PeakKib({"model", "import", (dir_ / "absent").string(), "--db", db_});
  const std::string lstm =
      Write("lstm.safetensors", testing::Reshaped("lstm.weight_hh_l0", {0, 10000}));
  const long lstm_kib = PeakKib({"model", "import", lstm, "--db", db_});
  const std::string header = Write("header.safetensors", testing::Join("{}", {}, 4ull << 30));
  const long header_kib = PeakKib({"model", "import", header, "--db", db_});
  std::printf("peak RSS of a refusal: no file %ld KiB, [0,10000] %ld KiB, 4 GB header %ld KiB\n",
              baseline, lstm_kib, header_kib);
  ASSERT_GT(baseline, 0);
  EXPECT_GT(lstm_kib, 0);
  EXPECT_GT(header_kib, 0);
  // The issue's bound: 64 MB above what the binary costs anyway (its floor
  // includes a sanitizer's shadow memory in that build).
  EXPECT_LT(lstm_kib - baseline, 64 * 1024);
  EXPECT_LT(header_kib - baseline, 64 * 1024);
}

}  // namespace
}  // namespace bc::formats
