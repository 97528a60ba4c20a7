#include "app/sweep/work.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "app/common/error.hpp"
#include "app/common/limits.hpp"
#include "app/common/output_file.hpp"
#include "app/common/progress.hpp"
#include "app/sweep/cell.hpp"
#include "app/sweep/plan.hpp"
#include "app/sweep/progress.hpp"
#include "db/store.hpp"
#include "engine/recorder.hpp"
#include "engine/regular_file.hpp"
#include "reports/escape.hpp"

namespace bc::app {
namespace fs = std::filesystem;
namespace {

std::string RandomToken() {
  std::random_device rd;
  std::ostringstream out;
  out << std::hex << rd() << rd() << rd() << rd();
  return out.str();
}

/// Most bytes of a claim's holder file (it is written at about 200).
constexpr std::uint64_t kMaxHolderBytes = 64 << 10;

struct Holder {
  std::string token, host, shard;
  std::int64_t pid = 0, claimed_ms = 0, heartbeat_ms = 0;
};

/// The holder file of a claim folder; empty when missing or unreadable (a
/// worker killed between mkdir and its first write).
std::optional<Holder> ReadHolder(const fs::path& cell_dir) {
  // On a shared disk, like a shard: a regular file of a few hundred bytes,
  // never a FIFO to wait on nor a file to read whole whatever its size.
  std::vector<std::uint8_t> bytes;
  try {
    bytes = ReadRegularFile((cell_dir / "holder").string(), kMaxHolderBytes);
  } catch (const RegularFileError&) {
    return std::nullopt;
  }
  try {
    const nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end());
    Holder h;
    h.token = j.at("token").get<std::string>();
    h.host = j.at("host").get<std::string>();
    h.shard = j.value("shard", "");
    h.pid = j.at("pid").get<std::int64_t>();
    h.claimed_ms = j.at("claimed_ms").get<std::int64_t>();
    h.heartbeat_ms = j.at("heartbeat_ms").get<std::int64_t>();
    return h;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

/// Gone: as db::ClaimStale judges a store's claim. A folder without a
/// readable holder is judged by its own age.
bool HolderGone(const fs::path& cell_dir, const std::optional<Holder>& h) {
  const std::int64_t now = UnixMsNow();
  if (!h) {
    struct stat st {};
    if (::stat(cell_dir.c_str(), &st) != 0) return true;
    return now - static_cast<std::int64_t>(st.st_mtime) * 1000 > db::kClaimHeartbeatMs;
  }
  db::ExperimentCell c;
  c.holder_host = h->host;
  c.holder_pid = h->pid;
  c.heartbeat_ms = h->heartbeat_ms;
  return db::ClaimStale(c, db::HostName(), now);
}

bool MakeDir(const fs::path& p) { return ::mkdir(p.c_str(), 0777) == 0; }

[[noreturn]] void FolderFail(const fs::path& p, const std::string& what) {
  throw CliError("claims folder " + p.string() + ": " + what);
}

}  // namespace

ClaimFolder::ClaimFolder(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) FolderFail(dir_, "cannot be made (" + ec.message() + ")");
  if (::access(dir_.c_str(), W_OK) != 0) FolderFail(dir_, std::strerror(errno));
}

fs::path ClaimFolder::DefaultFor(const std::string& main_path, std::int64_t id) {
  return fs::path(main_path + "-claims") / ("experiment-" + std::to_string(id));
}

fs::path ClaimFolder::CellDir(int number, const std::string& suffix) const {
  return dir_ / ("cell-" + std::to_string(number) + suffix);
}

bool ClaimFolder::Done(int number) const { return fs::exists(CellDir(number, ".done")); }

std::string ClaimFolder::Holder(int number) const {
  const fs::path cell = CellDir(number);
  if (!fs::exists(cell)) return "";
  const std::optional<bc::app::Holder> h = ReadHolder(cell);
  if (!h) return "a worker that is starting";
  // The file's text is another worker's, on a shared disk: escaped for the terminal.
  return "pid " + std::to_string(h->pid) + " on " + reports::TerminalText(h->host) + " (shard " +
         reports::TerminalText(h->shard) + "), heartbeat " +
         Duration((UnixMsNow() - h->heartbeat_ms) / 1000.0) + " ago";
}

std::unique_ptr<FolderClaim> ClaimFolder::Claim(int number, const std::string& shard) {
  const fs::path cell = CellDir(number);
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (Done(number)) return nullptr;
    if (MakeDir(cell)) {
      std::unique_ptr<FolderClaim> claim(
          new FolderClaim(cell, CellDir(number, ".done"), number, RandomToken(), shard));
      claim->WriteHolder();
      if (Done(number)) return nullptr;  // finished just before the mkdir; released
      return claim;
    }
    if (errno != EEXIST) FolderFail(cell, std::strerror(errno));
    const std::optional<bc::app::Holder> h = ReadHolder(cell);
    if (!HolderGone(cell, h)) return nullptr;
    // Take over: one taker per gone holder wins the mkdir of its marker.
    const std::string gone = h ? h->token : "none";
    if (!MakeDir(CellDir(number, ".taken-" + gone))) return nullptr;
    const std::optional<bc::app::Holder> again = ReadHolder(cell);
    if ((again ? again->token : "none") != gone) return nullptr;
    std::error_code ec;
    fs::remove_all(cell, ec);
  }
  return nullptr;
}

FolderClaim::FolderClaim(fs::path dir, fs::path done, int number, std::string token,
                         std::string shard)
    : dir_(std::move(dir)),
      done_(std::move(done)),
      number_(number),
      token_(std::move(token)),
      shard_(std::move(shard)),
      claimed_ms_(UnixMsNow()),
      renewed_ms_(claimed_ms_) {}

FolderClaim::~FolderClaim() {
  if (ended_ || !StillMine()) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);  // released: the next worker takes the cell at once
}

void FolderClaim::WriteHolder() {
  const nlohmann::json j = {{"token", token_},           {"host", db::HostName()},
                            {"pid", ::getpid()},         {"shard", shard_},
                            {"claimed_ms", claimed_ms_}, {"heartbeat_ms", renewed_ms_}};
  WriteOutputFile((dir_ / "holder").string(), j.dump() + "\n", {.replace = true, .store = ""});
}

bool FolderClaim::StillMine() const {
  const std::optional<bc::app::Holder> h = ReadHolder(dir_);
  return h && h->token == token_;
}

bool FolderClaim::Renew(bool force) {
  const std::int64_t now = UnixMsNow();
  if (!force && now - renewed_ms_ < db::kClaimHeartbeatMs) return true;
  if (!StillMine()) return false;
  renewed_ms_ = now;
  WriteHolder();
  return true;
}

void FolderClaim::MarkDone() {
  const nlohmann::json j = {
      {"shard", shard_}, {"host", db::HostName()}, {"pid", ::getpid()}, {"done_ms", UnixMsNow()}};
  WriteOutputFile(done_.string(), j.dump() + "\n", {.replace = true, .store = ""});
  ended_ = true;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

bool MakeShard(const db::Store& main, const std::string& path, const db::ShardInfo& info,
               const std::vector<std::int64_t>& pool, const std::function<void()>& before_publish) {
  const fs::path final_path(path);
  const fs::path making =
      final_path.parent_path() / ("." + final_path.filename().string() + ".making-" + info.uuid);
  const auto drop = [&] {
    std::error_code ec;
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      fs::remove(making.string() + suffix, ec);
    }
  };
  try {
    {
      db::Store shard = db::Store::OpenForWriting(making.string());
      shard.InitShard(main, info, pool);
    }  // closed: its WAL is checkpointed into the file and removed
    if (before_publish) before_publish();
  } catch (...) {
    drop();
    throw;
  }
  const bool published = ::link(making.c_str(), final_path.c_str()) == 0;
  const int err = errno;
  drop();
  if (!published && err != EEXIST) {
    throw CliError("--shard " + path + ": cannot create it (" + std::strerror(err) + ")");
  }
  return published;
}

WorkOutcome RunWork(const WorkRequest& r, const ExperimentProgressFn& progress,
                    const std::atomic<bool>* stop) {
  // Everything is checked before the shard is made or written.
  db::Store main = db::Store::OpenReadOnly(r.main_path);
  ExperimentConfig config;
  const ExperimentRecord record = main.GetExperiment(r.experiment_id);
  config = ExperimentConfig::FromJson(record.config_json);
  std::vector<db::ExperimentCell> cells = main.ListExperimentCells(record.id);
  const std::string id_text = "experiment " + std::to_string(record.id);
  if (cells.empty()) {
    throw CliError(id_text +
                   " has no cells stored (it predates them); run bcstation experiment "
                   "--sim --resume " +
                   std::to_string(record.id) + " once to add them");
  }
  if (r.cell && (*r.cell < 1 || *r.cell > static_cast<int>(cells.size()))) {
    throw CliError("--cell " + std::to_string(*r.cell) + ": " + id_text + " has cells 1.." +
                   std::to_string(cells.size()));
  }
  {
    std::error_code ec;
    if (fs::exists(r.shard_path) && fs::equivalent(r.shard_path, r.main_path, ec)) {
      throw CliError("--shard " + r.shard_path + ": is the main store; a worker writes its own");
    }
  }
  if (fs::exists(r.shard_path)) {
    const db::Store existing = db::Store::OpenReadOnly(r.shard_path);
    const std::optional<db::ShardInfo> info = existing.GetShardInfo();
    if (!info) {
      throw CliError("--shard " + r.shard_path +
                     ": not a shard (give a new file, or a shard a "
                     "worker of this experiment made)");
    }
    if (info->experiment_id != record.id ||
        existing.GetExperiment(info->experiment_id).config_json != record.config_json) {
      throw CliError("--shard " + r.shard_path + ": a shard of experiment " +
                     std::to_string(info->experiment_id) + " of another store, not of " + id_text +
                     " of " + r.main_path);
    }
  }
  ClaimFolder claims(r.claims.empty() ? ClaimFolder::DefaultFor(r.main_path, record.id) : r.claims);

  if (!fs::exists(r.shard_path)) {
    db::ShardInfo info;
    info.uuid = RandomToken();
    info.experiment_id = record.id;
    info.main_path = fs::absolute(r.main_path).lexically_normal().string();
    info.host = db::HostName();
    info.pid = ::getpid();
    info.created_ms = UnixMsNow();
    MakeShard(main, r.shard_path, info, config.demo_ids);  // or another worker made it just now
  }
  db::Store shard = db::Store::OpenForWriting(r.shard_path);
  if (!shard.GetShardInfo()) {
    throw CliError("--shard " + r.shard_path +
                   ": not a shard (give a new file, or a shard a worker of this experiment made)");
  }
  // One worker per shard: a shard another live worker writes is refused
  // before this one claims anything there.
  const auto refuse_if_shared = [&] {
    const std::string host = db::HostName();
    for (const db::ExperimentCell& c : shard.ListExperimentCells(record.id)) {
      if (c.status == db::CellStatus::kClaimed && c.holder_pid != ::getpid() &&
          !db::ClaimStale(c, host, UnixMsNow())) {
        throw CliError("--shard " + r.shard_path + ": in use by pid " +
                       std::to_string(c.holder_pid) + " on " + c.holder_host + " (cell " +
                       std::to_string(c.number) + "); every worker needs its own shard");
      }
    }
  };
  refuse_if_shared();

  WorkOutcome out;
  out.cells = static_cast<int>(cells.size());
  ProgressView view(progress, config);
  view.p().experiment_id = record.id;
  ExperimentOutcome counts;
  const auto main_done = [&](int number) {
    return cells[static_cast<std::size_t>(number - 1)].status == db::CellStatus::kDone;
  };
  bool took_any = false;
  for (int number = r.cell.value_or(1); number <= (r.cell ? *r.cell : out.cells); ++number) {
    if (Stopped(stop)) break;
    if (main_done(number) || claims.Done(number)) continue;
    std::unique_ptr<FolderClaim> hold = claims.Claim(number, r.shard_path);
    if (!hold) {
      if (claims.Done(number)) continue;
      if (r.cell)
        throw CliError("--cell " + std::to_string(number) + ": held by " + claims.Holder(number));
      out.held.push_back(number);
      continue;
    }
    took_any = true;
    refuse_if_shared();
    std::unique_ptr<db::CellClaim> claim = shard.ClaimCell(record.id, number);
    if (!claim) {
      const db::ExperimentCell c = shard.ListExperimentCells(record.id)[number - 1];
      if (c.status == db::CellStatus::kDone) {  // done before a kill left no marker
        hold->MarkDone();
        continue;
      }
      throw CliError("--shard " + r.shard_path + ": in use by pid " + std::to_string(c.holder_pid) +
                     " on " + c.holder_host + "; every worker needs its own shard");
    }
    std::vector<db::ExperimentCell> seen = cells;
    for (db::ExperimentCell& c : seen) {
      if (claims.Done(c.number)) c.status = db::CellStatus::kDone;
    }
    view.SetCells(seen);
    const CellEnd end = RunCell(
        main, shard, config, record.id, *claim, view, counts, stop,
        [&](bool force) { return hold->Renew(force); }, TrainThreadsPerJob(1));
    if (end == CellEnd::kDone) {
      hold->MarkDone();
      out.done.push_back(number);
    }
    if (end == CellEnd::kStopped) break;
  }
  out.stopped = Stopped(stop);
  out.nothing_left = !took_any && out.held.empty();
  out.models_trained = counts.models_trained;
  out.trials_run = counts.trials_run;
  out.seconds = view.Elapsed();
  view.p().eta_seconds = 0.0;
  view.Report("done");
  return out;
}

}  // namespace bc::app
