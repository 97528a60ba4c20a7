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
#include <span>
#include <string>

#include "db/store.hpp"
#include "formats/model_file.hpp"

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

}  // namespace bc::fuzz
