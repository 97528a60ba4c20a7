// `bcstation demos list|exclude|include`: who drove each demo and on which
// clock, and the operator's exclusions, kept in the store and honoured by
// train, new experiments' pools, exports and db check. Nothing is deleted.
#include <gtest/gtest.h>

#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::testing {
namespace {

class DemosCli : public CliFixture {
 protected:
  DemosCli() : CliFixture("demos-cli") {}
  RunResult Run(const std::string& args) { return Bcstation(args + " --db " + db_); }
};

TEST_F(DemosCli, ListSaysWhoDroveItAndThatTheSimulatorsClockIsVirtual) {
  ASSERT_EQ(Run("collect --sim --count 2 --quiet").code, 0);
  const RunResult list = Run("demos list");
  ASSERT_EQ(list.code, 0) << list.out;
  EXPECT_EQ(Lines(list.out), 2) << list.out;
  EXPECT_NE(list.out.find("sim operator"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("virtual"), std::string::npos) << list.out;
  EXPECT_EQ(list.out.find("10.0 Hz"), std::string::npos) << list.out;  // it never ran at 10 Hz
}

TEST_F(DemosCli, ExcludedDemoIsKeptListedAndLeftOutOfTrainingAndExports) {
  ASSERT_EQ(Run("collect --sim --count 6 --quiet").code, 0);
  // Refusals first, each one line, nothing stored.
  for (const std::string& bad : {std::string("demos exclude 2"),
                                 std::string("demos exclude 2 --reason '  '"),
                                 std::string("demos exclude 99 --reason x"),
                                 std::string("demos include 2")}) {
    const RunResult r = Run(bad);
    EXPECT_NE(r.code, 0) << bad;
    EXPECT_EQ(Lines(r.out), 1) << bad << ": " << r.out;
  }
  {
    const db::Store store = db::Store::OpenReadOnly(db_);
    EXPECT_TRUE(store.ExclusionLog(2).empty());
  }
  const RunResult x = Run("demos exclude 2 --reason 'never closed while centred'");
  ASSERT_EQ(x.code, 0) << x.out;
  EXPECT_NE(x.out.find("demo 2 excluded: never closed while centred"), std::string::npos);
  EXPECT_NE(Run("demos exclude 2 --reason again").code, 0);  // excluded already

  const RunResult list = Run("demos list");
  EXPECT_NE(list.out.find("EXCLUDED: never closed while centred"), std::string::npos) << list.out;
  EXPECT_EQ(Lines(list.out), 6);  // kept
  const RunResult check = Run("db check");
  EXPECT_EQ(check.code, 0) << check.out;
  EXPECT_NE(check.out.find("excluded: demo 2 ("), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("never closed while centred"), std::string::npos);

  // train: the split is of the 5 demos left.
  ASSERT_EQ(Run("train --rep delta --demos 2 --epochs 1 --min-steps 2 --quiet").code, 0);
  {
    const db::Store store = db::Store::OpenReadOnly(db_);
    const ModelRecord m = store.GetModel(1);
    for (const auto* part : {&m.train_demo_ids, &m.val_demo_ids, &m.test_demo_ids}) {
      for (const std::int64_t id : *part) EXPECT_NE(id, 2);
    }
  }
  // export: passed over by default, refused by id.
  const std::string out = (dir_ / "d.hdf5").string();
  const RunResult by_id = Run("dataset export --demos 2 -o " + out);
  EXPECT_NE(by_id.code, 0);
  EXPECT_NE(by_id.out.find("demo 2 is excluded"), std::string::npos) << by_id.out;
  EXPECT_EQ(Lines(by_id.out), 1);
  const RunResult exported = Run("dataset export -o " + out);
  ASSERT_EQ(exported.code, 0) << exported.out;
  EXPECT_NE(exported.out.find("wrote 5 demos"), std::string::npos) << exported.out;

  // include: back, and the log keeps both rows.
  const RunResult in = Run("demos include 2");
  ASSERT_EQ(in.code, 0) << in.out;
  EXPECT_EQ(Run("demos list").out.find("EXCLUDED"), std::string::npos);
  const db::Store store = db::Store::OpenReadOnly(db_);
  const auto log = store.ExclusionLog(2);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_TRUE(log[0].excluded);
  EXPECT_EQ(log[0].reason, "never closed while centred");
  EXPECT_FALSE(log[1].excluded);
}

}  // namespace
}  // namespace bc::testing
