#include "app/common/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace bc::app {
namespace {

namespace fs = std::filesystem;

constexpr std::array<char, 16> kSqliteMagic = {'S', 'Q', 'L', 'i', 't', 'e', ' ', 'f',
                                               'o', 'r', 'm', 'a', 't', ' ', '3', '\0'};
constexpr const char* kStoreSuffixes[] = {"", "-wal", "-shm", "-journal"};

std::string Errno(int e) { return std::strerror(e); }

[[noreturn]] void Refuse(OutputProblem problem, const std::string& path, const std::string& why) {
  throw OutputError(problem, path + ": " + why);
}

fs::path Folder(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

fs::path Canonical(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p) : c;
}

/// The store or one of its side files, by name (also when not there yet: a
/// stray -wal beside the store would be taken for its journal) or by inode.
bool IsStoreFile(const std::string& path, const struct stat* target, const std::string& store) {
  if (store.empty()) return false;
  const fs::path name = Canonical(path);
  for (const char* suffix : kStoreSuffixes) {
    const std::string side = store + suffix;
    if (name == Canonical(side)) return true;
    struct stat st {};
    if (target && ::stat(side.c_str(), &st) == 0 && st.st_dev == target->st_dev &&
        st.st_ino == target->st_ino) {
      return true;
    }
  }
  return false;
}

bool HasSqliteHeader(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    Refuse(OutputProblem::kIo, path, "cannot be read to check what it is (" + Errno(errno) + ")");
  }
  std::array<char, 16> head{};
  std::size_t got = 0;
  while (got < head.size()) {
    const ssize_t n = ::read(fd, head.data() + got, head.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return got == head.size() && head == kSqliteMagic;
}

std::string TempName(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const auto tick = std::chrono::steady_clock::now().time_since_epoch().count();
  char suffix[64];
  std::snprintf(suffix, sizeof suffix, ".%ld-%u-%llx.tmp", static_cast<long>(::getpid()),
                counter.fetch_add(1), static_cast<unsigned long long>(tick) & 0xFFFFFFull);
  return (Folder(path) / ("." + fs::path(path).filename().string() + suffix)).string();
}

void SyncFolder(const std::string& path) {
  const std::string folder = Folder(path).string();
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  int err = fd < 0 ? errno : 0;
  if (fd >= 0) {
    if (::fsync(fd) != 0 && errno != EINVAL) err = errno;  // EINVAL: the folder cannot be synced
    ::close(fd);
  }
  if (err != 0) {
    Refuse(OutputProblem::kIo, path,
           "written, but its folder " + folder + " could not be synced (" + Errno(err) + ")");
  }
}

/// rename() that fails with EEXIST instead of replacing (RENAME_NOREPLACE;
/// link + unlink where the file system lacks it).
int RenameNoReplace(const std::string& from, const std::string& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return -1;
  if (::link(from.c_str(), to.c_str()) != 0) return -1;
  ::unlink(from.c_str());
  return 0;
}

}  // namespace

bool OutputTargetExists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

void CheckOutputTarget(const std::string& path, const OutputPolicy& policy) {
  if (path.empty()) throw OutputError(OutputProblem::kIo, "no output file given");
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno != ENOENT)
      Refuse(OutputProblem::kIo, path, "cannot be checked (" + Errno(errno) + ")");
    if (IsStoreFile(path, nullptr, policy.store)) {
      Refuse(OutputProblem::kStore, path,
             "belongs to the open store " + policy.store + "; refusing to write it");
    }
    return;
  }
  if (S_ISLNK(st.st_mode)) {
    Refuse(OutputProblem::kSymlink, path,
           "is a symlink; refusing to write through it (name the real file)");
  }
  if (S_ISDIR(st.st_mode)) Refuse(OutputProblem::kNotRegular, path, "is a directory");
  if (!S_ISREG(st.st_mode)) Refuse(OutputProblem::kNotRegular, path, "is not a regular file");
  if (IsStoreFile(path, &st, policy.store)) {
    Refuse(OutputProblem::kStore, path,
           "is the open store " + policy.store + "; refusing to overwrite it");
  }
  if (HasSqliteHeader(path)) {
    Refuse(OutputProblem::kSqlite, path, "is an SQLite database; refusing to overwrite it");
  }
  if (!policy.replace) Refuse(OutputProblem::kExists, path, "exists; use --force to replace it");
}

OutputFile::OutputFile(std::string path, OutputPolicy policy)
    : path_(std::move(path)), policy_(std::move(policy)) {
  CheckOutputTarget(path_, policy_);
  struct stat old {};
  const bool replacing = ::stat(path_.c_str(), &old) == 0;
  for (int attempt = 0; fd_ < 0; ++attempt) {
    temp_ = TempName(path_);
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd_ < 0 && (errno != EEXIST || attempt == 100)) {
      const int e = errno;
      temp_.clear();
      Refuse(OutputProblem::kIo, path_,
             "cannot create a file in " + Folder(path_).string() + " (" + Errno(e) + ")");
    }
  }
  // A replaced file keeps its permissions.
  if (replacing) ::fchmod(fd_, old.st_mode & 07777);
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void OutputFile::Write(std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) Refuse(OutputProblem::kIo, path_, "write failed (" + Errno(errno) + ")");
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void OutputFile::Commit() {
  if (committed_) return;
  if (::fsync(fd_) != 0) Refuse(OutputProblem::kIo, path_, "write failed (" + Errno(errno) + ")");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) Refuse(OutputProblem::kIo, path_, "write failed (" + Errno(errno) + ")");
  // Again, right before the rename: the target may have changed meanwhile.
  CheckOutputTarget(path_, policy_);
  const int rc =
      policy_.replace ? std::rename(temp_.c_str(), path_.c_str()) : RenameNoReplace(temp_, path_);
  if (rc != 0) {
    if (errno == EEXIST) Refuse(OutputProblem::kExists, path_, "exists; use --force to replace it");
    Refuse(OutputProblem::kIo, path_, "cannot be put in place (" + Errno(errno) + ")");
  }
  committed_ = true;
  SyncFolder(path_);
}

void WriteOutputFile(const std::string& path, std::string_view bytes, const OutputPolicy& policy) {
  OutputFile out(path, policy);
  out.Write(bytes);
  out.Commit();
}

void WriteOutputFile(const std::string& path, std::span<const std::uint8_t> bytes,
                     const OutputPolicy& policy) {
  WriteOutputFile(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                  policy);
}

}  // namespace bc::app
