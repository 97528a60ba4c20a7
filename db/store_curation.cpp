// The operator's curation of the record: demo exclusions (a log, never
// edited) and a retrained model superseding its cell's earlier one.
#include <unistd.h>

#include <algorithm>

#include "db/rows.hpp"
#include "db/store.hpp"

namespace bc::db {
namespace {

/// One line, surrounding blanks removed.
std::string OneLine(std::string s) {
  std::replace_if(s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r' || c == '\t'; },
                  ' ');
  const auto first = s.find_first_not_of(' ');
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(' ') - first + 1);
}

}  // namespace

void Store::SetDemoSource(std::int64_t id, const std::string& source) {
  Statement st(*db_, "UPDATE demos SET source = ? WHERE id = ?");
  st.AddAll(source, id).Run();
  if (db_->Changes() == 0) db_->Fail("no demo " + std::to_string(id));
}

DemoInfo Store::ExcludeDemo(std::int64_t id, const std::string& reason) {
  const std::string why = OneLine(reason);
  if (why.empty()) db_->Fail("demo " + std::to_string(id) + ": an exclusion needs a reason");
  Transaction tx(*db_);
  const DemoInfo d = GetDemo(id);
  if (d.excluded) {
    db_->Fail("demo " + std::to_string(id) + " is excluded already (" + d.excluded->reason + ")");
  }
  Statement st(*db_,
               "INSERT INTO demo_exclusions (demo_id, seq, excluded, reason, at_ms) VALUES (?1,"
               " (SELECT coalesce(max(seq), 0) + 1 FROM demo_exclusions WHERE demo_id = ?1), 1,"
               " ?2, ?3)");
  st.AddAll(id, why, NowMs()).Run();
  tx.Commit();
  return GetDemo(id);
}

DemoInfo Store::IncludeDemo(std::int64_t id) {
  Transaction tx(*db_);
  const DemoInfo d = GetDemo(id);
  if (!d.excluded) db_->Fail("demo " + std::to_string(id) + " is not excluded");
  Statement st(*db_,
               "INSERT INTO demo_exclusions (demo_id, seq, excluded, reason, at_ms) VALUES (?1,"
               " (SELECT coalesce(max(seq), 0) + 1 FROM demo_exclusions WHERE demo_id = ?1), 0,"
               " '', ?2)");
  st.AddAll(id, NowMs()).Run();
  tx.Commit();
  return GetDemo(id);
}

std::vector<Store::ExclusionEntry> Store::ExclusionLog(std::int64_t demo_id) const {
  Statement st(*db_,
               "SELECT excluded, reason, at_ms FROM demo_exclusions WHERE demo_id = ? ORDER BY seq");
  st.Add(demo_id);
  std::vector<ExclusionEntry> out;
  while (st.Step()) out.push_back({st.Int(0) == 1, st.Text(1), st.Int(2)});
  return out;
}

Store::CellModel Store::InsertCellModel(const ModelRecord& m) {
  if (!m.experiment_id) db_->Fail("a cell's model needs its experiment");
  Transaction tx(*db_);
  GetExperiment(*m.experiment_id);  // "no experiment 12"
  const int count = static_cast<int>(m.train_demo_ids.size());
  std::optional<std::int64_t> cell_id, old;
  {
    Statement find(*db_,
                   "SELECT id, model_id FROM experiment_cells WHERE experiment_id = ? AND"
                   " demo_count = ? AND rep = ? AND seed = ?");
    find.AddAll(*m.experiment_id, count, ToString(m.rep), m.hyper.seed);
    if (find.Step()) {
      cell_id = find.Int(0);
      old = find.OptionalInt(1);
    }
  }
  const std::int64_t now = NowMs();
  if (!cell_id) {
    Statement add(*db_,
                  "INSERT INTO experiment_cells (experiment_id, cell, demo_count, rep, seed,"
                  " status, holder_pid, holder_host, claim_token, claimed_ms, heartbeat_ms)"
                  " VALUES (?1, (SELECT coalesce(max(cell), 0) + 1 FROM experiment_cells WHERE"
                  " experiment_id = ?1), ?2, ?3, ?4, 'claimed', ?5, ?6, 0, ?7, ?7)");
    add.AddAll(*m.experiment_id, count, ToString(m.rep), m.hyper.seed,
               static_cast<std::int64_t>(getpid()), HostName(), now)
        .Run();
    cell_id = db_->LastInsertId();
  }
  if (old) {
    Statement free(*db_, "UPDATE models SET cell_id = NULL WHERE id = ?");
    free.Add(*old).Run();
  }
  const std::int64_t id = InsertModel(m);
  Statement own(*db_, "UPDATE models SET cell_id = ? WHERE id = ?");
  own.AddAll(*cell_id, id).Run();
  Statement done(*db_,
                 "UPDATE experiment_cells SET model_id = ?, status = 'done', holder_pid = ?,"
                 " holder_host = ?, heartbeat_ms = ? WHERE id = ?");
  done.AddAll(id, static_cast<std::int64_t>(getpid()), HostName(), now, *cell_id).Run();
  if (old) {
    Statement mark(*db_, "UPDATE models SET superseded_by = ? WHERE id = ?");
    mark.AddAll(id, *old).Run();
  }
  tx.Commit();
  return {id, old};
}

}  // namespace bc::db
