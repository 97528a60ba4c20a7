// Opening a store for reading or for writing, and what each refusal says.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "db/schema.hpp"
#include "db/store.hpp"
#include "tests/db/store_fixture.hpp"

namespace bc::db {
namespace {

/// The problem code (and message) of what `open` throws; kOther if nothing.
template <typename Open>
StoreError Refusal(Open&& open) {
  try {
    open();
  } catch (const StoreError& e) {
    return e;
  }
  return StoreError("no refusal", StoreProblem::kOther);
}

TEST_F(StoreTest, PathsThatNeverReachDiskAreRefusedByEveryOpen) {
  for (const std::string& path :
       {std::string(), std::string(":memory:"), "file:" + PathIn("u.db") + "?mode=memory",
        "FILE:" + PathIn("u.db")}) {
    EXPECT_EQ(Refusal([&] { Store s(path); }).problem(), StoreProblem::kBadPath) << path;
    EXPECT_EQ(Refusal([&] { Store::OpenReadOnly(path); }).problem(), StoreProblem::kBadPath);
    EXPECT_EQ(Refusal([&] { Store::OpenForWriting(path); }).problem(), StoreProblem::kBadPath);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir_));
}

TEST_F(StoreTest, ReadOnlyOpenOfAnEmptyFileIsNotAStoreAndWritesNothing) {
  const std::string path = PathIn("empty.db");
  std::ofstream(path).close();
  const StoreError e = Refusal([&] { Store::OpenReadOnly(path); });
  EXPECT_EQ(e.problem(), StoreProblem::kNotStore);
  EXPECT_EQ(std::string(e.what()), path + ": not a bcstation store (empty file)");
  EXPECT_EQ(std::filesystem::file_size(path), 0u);
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(path + "-shm"));
  // Only a writer initialises it.
  Store::OpenForWriting(path);
  EXPECT_GT(std::filesystem::file_size(path), 0u);
  EXPECT_NO_THROW(Store::OpenReadOnly(path));
}

TEST_F(StoreTest, ReadOnlyStoreReadsButCannotWrite) {
  const std::string path = PathIn("s.db");
  std::int64_t id = 0;
  {
    Store store(path);
    auto w = store.BeginDemo(SampleDemo());
    id = w->id();
    ASSERT_TRUE(w->Append(SampleFrame(0)).ok());
    DemoInfo done = SampleDemo();
    done.status = DemoStatus::kComplete;
    ASSERT_TRUE(w->Finish(done).ok());
  }
  const std::string before = ReadBytes(path);
  Store reader = Store::OpenReadOnly(path);
  EXPECT_EQ(reader.ListDemos().size(), 1u);
  EXPECT_TRUE(reader.Check().healthy);
  const StoreError e = Refusal([&] { reader.SetDemoStatus(id, DemoStatus::kDiscarded); });
  EXPECT_EQ(e.problem(), StoreProblem::kReadOnly) << e.what();
  EXPECT_EQ(ReadBytes(path), before);
}

TEST_F(StoreTest, MissingFileAndFolderAreRefusedByName) {
  const StoreError missing = Refusal([&] { Store::OpenReadOnly(PathIn("none.db")); });
  EXPECT_EQ(missing.problem(), StoreProblem::kMissing);
  EXPECT_EQ(std::string(missing.what()), PathIn("none.db") + ": no such store");
  EXPECT_EQ(Refusal([&] {
              Store::OpenForWriting(PathIn("none.db"), Store::IfMissing::kRefuse);
            }).problem(),
            StoreProblem::kMissing);
  EXPECT_FALSE(std::filesystem::exists(PathIn("none.db")));
  EXPECT_EQ(Refusal([&] { Store::OpenForWriting(dir_.string()); }).problem(),
            StoreProblem::kNotStore);
}

TEST_F(StoreTest, LockHeldPastTheBusyTimeoutIsLocked) {
  const std::string path = PathIn("s.db");
  Store store(path);
  Connection holder(path, false);
  holder.Exec("BEGIN IMMEDIATE");
  Connection waiter(path, false);
  waiter.SetBusyTimeoutMs(100);
  const StoreError e = Refusal([&] { waiter.Exec("BEGIN IMMEDIATE"); });
  EXPECT_EQ(e.problem(), StoreProblem::kLocked);
  EXPECT_EQ(std::string(e.what()).rfind(path + ": locked: another process", 0), 0u) << e.what();
  holder.Exec("ROLLBACK");
}

TEST_F(StoreTest, WaitingWriterGetsTheLockWhenItIsReleased) {
  const std::string path = PathIn("s.db");
  Store store(path);
  Connection holder(path, false);
  holder.Exec("BEGIN IMMEDIATE");
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    holder.Exec("ROLLBACK");
  });
  Connection waiter(path, false);
  EXPECT_NO_THROW(waiter.Exec("BEGIN IMMEDIATE; ROLLBACK"));
  release.join();
}

TEST_F(StoreTest, BatchedWriterHoldsNoLockBetweenGroups) {
  const std::string path = PathIn("s.db");
  Store store(path);
  auto writer = store.BeginDemo(SampleDemo(), FlushPolicy::kBatched);
  for (int i = 0; i < kGroupCommitFrames + 3; ++i) ASSERT_TRUE(writer->Append(SampleFrame(i)).ok());
  // While the loop computes the next frame another process can write.
  Connection other(path, false);
  other.SetBusyTimeoutMs(0);
  EXPECT_NO_THROW(other.Exec("BEGIN IMMEDIATE; ROLLBACK"));
  DemoInfo done = SampleDemo();
  done.status = DemoStatus::kComplete;
  ASSERT_TRUE(writer->Finish(done).ok());
  EXPECT_EQ(store.GetDemo(writer->id()).frame_count, kGroupCommitFrames + 3);
}

/// Overwrites the b-tree page header of a page in the middle of the file.
void DamageMiddlePage(const std::string& path) {
  constexpr std::uintmax_t kPage = 65536;
  const std::uintmax_t pages = std::filesystem::file_size(path) / kPage;
  ASSERT_GE(pages, 6u);
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(pages / 2 * kPage));
  const std::string junk(64, '\xA5');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

TEST_F(StoreTest, WriterOpenRefusesADamagedStoreReaderStillChecksIt) {
  const std::string path = PathIn("s.db");
  {
    Store store(path);
    auto w = store.BeginDemo(SampleDemo(), FlushPolicy::kBatched);
    for (int i = 0; i < 60; ++i) ASSERT_TRUE(w->Append(SampleFrame(i)).ok());
  }
  DamageMiddlePage(path);
  const StoreError e = Refusal([&] { Store::OpenForWriting(path); });
  EXPECT_EQ(e.problem(), StoreProblem::kCorrupt) << e.what();
  EXPECT_NE(std::string(e.what()).find("the store is damaged"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("bcstation db check"), std::string::npos) << e.what();
  // A reader still opens it (db check reports the damage).
  const Store reader = Store::OpenReadOnly(path);
  try {
    EXPECT_FALSE(reader.Check().healthy);
  } catch (const StoreError& damaged) {
    EXPECT_EQ(damaged.problem(), StoreProblem::kCorrupt);
  }
}

}  // namespace
}  // namespace bc::db
