#pragma once
// The bodies of the fuzz targets, shared by the libFuzzer binaries
// (tests/fuzz/fuzz_*.cpp, `./bootstrap fuzz`) and by the ordinary suite,
// which replays every corpus file through them (FuzzCorpus.*), so an input
// that once crashed a reader stays a test. A body may throw only the
// reader's own one-line error types; anything else (a crash, a sanitizer
// report, std::bad_alloc, another exception) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "app/common/error.hpp"
#include "app/dataset/robomimic.hpp"
#include "db/store.hpp"
#include "formats/model_file.hpp"
#include "formats/robomimic_hdf5.hpp"
#include "tests/fuzz/merge_fixture.hpp"

namespace bc::fuzz {

/// A model file as `model import` reads it: the bytes of a whole file.
inline void FuzzModelFile(const std::uint8_t* data, std::size_t size) {
  try {
    const ModelRecord m = formats::ReadModelFile(std::span<const std::uint8_t>(data, size));
    // An accepted file must export again (its sizes are consistent).
    (void)formats::ModelFileBytes(m);
  } catch (const formats::FormatError&) {
  }
}

/// A store file as the read-only commands (db check, demos/models/trials
/// list, report) open it, then as a writing command opens it.
inline void FuzzStoreOpen(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("bc-fuzz-store-" + std::to_string(::getpid()) + ".db");
  auto clean = [&] {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      std::filesystem::remove(path.string() + suffix);
    }
  };
  clean();
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    const db::Store store = db::Store::OpenReadOnly(path.string());
    (void)store.Check();
    for (const DemoInfo& d : store.ListDemos()) (void)store.LoadFrames(d.id);
    for (const ModelRecord& m : store.ListModels()) (void)store.GetModel(m.id);
    for (const TrialInfo& t : store.ListTrials()) (void)store.LoadTrialSteps(t.id);
    (void)store.ListExperiments();
  } catch (const db::StoreError&) {
  }
  try {
    db::Store store = db::Store::OpenForWriting(path.string(), db::Store::IfMissing::kRefuse);
    (void)store.Check();
  } catch (const db::StoreError&) {
  }
  clean();
}

/// A shard file as `db merge SHARD --into MAIN` reads it, into a small main
/// store built once (tests/fuzz/merge_fixture.hpp), then `db check` of the
/// main store after the merge. A refused shard must leave MAIN as it was.
inline void FuzzMerge(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const std::string main = (dir / ("bc-fuzz-merge-main-" + tag + ".db")).string();
  const std::string shard = (dir / ("bc-fuzz-merge-shard-" + tag + ".db")).string();
  static const std::vector<std::uint8_t> main_bytes = [&] {
    MakeMergeMain(main);
    std::ifstream in(main, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
  }();
  auto put = [](const std::string& path, const std::uint8_t* bytes, std::size_t n) {
    RemoveStore(path);
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
      if (n > 0) std::fwrite(bytes, 1, n, f);
      std::fclose(f);
    }
  };
  put(main, main_bytes.data(), main_bytes.size());
  put(shard, data, size);
  const MergeRules rules;
  try {
    db::Store store = db::Store::OpenForWriting(main, db::Store::IfMissing::kRefuse);
    bool merged = false;
    try {
      store.MergeShards({shard}, rules);
      merged = true;
    } catch (const db::StoreError&) {
    }
    if (!merged && store.ListModels().size() + store.ListTrials().size() != 0) {
      __builtin_trap();  // a refused merge wrote something
    }
    (void)store.Check(&rules);
  } catch (const db::StoreError&) {
  }
  RemoveStore(main);
  RemoveStore(shard);
}

/// Bytes as an HDF5 file, read as `dataset info` and checked as `dataset
/// import` checks a file before it touches a store (the import writes only
/// what CheckImport passed). Refusals are FormatError or CliError.
inline void FuzzImport(const std::uint8_t* data, std::size_t size) {
  // A file on which HDF5 loops is refused when the probe's limit runs out:
  // 2 s, not the station's 30, so such an input costs the fuzzer little.
  static const bool limited = (formats::SetProbeLimit(std::chrono::seconds(2)), true);
  (void)limited;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("bc-fuzz-import-" + std::to_string(::getpid()) + ".hdf5"))
                               .string();
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    const formats::RobomimicReader reader(path);
    (void)reader.ActionRange();
    (void)reader.Shapes(reader.summary().demos.front());
    app::ImportRequest request;
    request.file = path;
    request.placement = -1.0;  // left
    request.env_args = reader.summary().env_args;
    (void)app::CheckImport(reader, request);
  } catch (const formats::FormatError&) {
  } catch (const app::CliError&) {
  }
  std::filesystem::remove(path);
}

}  // namespace bc::fuzz
