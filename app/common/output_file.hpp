#pragma once
// Every file the station writes for a person (an exported model, a report, a
// PNG, a contact sheet) goes through here, so no command can destroy the
// record or leave half a file behind:
//
//  - the bytes go to a fresh temporary file in the target's folder (created
//    with O_EXCL), are fsync'ed, and the temporary is renamed onto the
//    target, then the folder is fsync'ed. A full disk, a crash or a kill
//    leaves either the old file or the new one, never a mix; on any error the
//    temporary is removed and the target is untouched.
//  - some targets are always refused: the open store (same inode, and its
//    -wal, -shm and -journal files), any SQLite database (by its header),
//    a symlink (the link is never followed), anything but a regular file.
//  - an existing regular file is replaced only when the caller says so
//    (`--force`, or the console's "replace? y" answer); without it the final
//    rename refuses atomically (RENAME_NOREPLACE), so a file that appears
//    meanwhile is not overwritten either.
//
// Errors are OutputError (a CliError: one line naming the file and the
// problem) with a code, so callers decide on the code, never on the text.
// Not thread-safe per object; distinct objects may be used from any thread.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "app/common/error.hpp"

namespace bc::app {

enum class OutputProblem {
  kExists,      ///< a regular file is there and replacing was not allowed
  kSymlink,     ///< the target is a symlink
  kNotRegular,  ///< a directory, device, FIFO or socket
  kStore,       ///< the open store or one of its -wal / -shm / -journal files
  kSqlite,      ///< an SQLite database (header "SQLite format 3\0")
  kIo,          ///< the folder or the disk refused (permissions, full disk, ...)
};

struct OutputError : CliError {
  OutputError(OutputProblem problem, const std::string& what) : CliError(what), problem(problem) {}
  OutputProblem problem;
};

struct OutputPolicy {
  /// Replace an existing regular file (never a store, an SQLite file or a symlink).
  bool replace = false;
  /// The store the command has open; empty when none. It and its side files are never written.
  std::string store;
};

/// Throws OutputError when `path` may not be written under `policy`; writes nothing.
void CheckOutputTarget(const std::string& path, const OutputPolicy& policy);

/// Whether something (a file, a link, anything) is at `path`; never follows a link.
bool OutputTargetExists(const std::string& path);

/// One output being written: a temporary beside the target until Commit.
/// The destructor removes the temporary unless Commit succeeded. Not copyable.
class OutputFile {
 public:
  /// Checks the target (throws OutputError) and creates the temporary.
  OutputFile(std::string path, OutputPolicy policy);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// Appends bytes to the temporary.
  void Write(std::string_view bytes);
  /// The temporary's path, for writers that only take a path (it exists, empty,
  /// and is renamed onto the target by Commit).
  const std::string& temp_path() const { return temp_; }
  const std::string& path() const { return path_; }
  /// fsync, check the target again, rename onto it, fsync the folder.
  void Commit();

 private:
  std::string path_;
  OutputPolicy policy_;
  std::string temp_;
  int fd_ = -1;
  bool committed_ = false;
};

/// The whole of `bytes` as `path`, through an OutputFile.
void WriteOutputFile(const std::string& path, std::string_view bytes, const OutputPolicy& policy);
void WriteOutputFile(const std::string& path, std::span<const std::uint8_t> bytes,
                     const OutputPolicy& policy);

}  // namespace bc::app
