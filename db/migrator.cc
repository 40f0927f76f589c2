#include <string>

#include "db/migrations.h"

namespace kickoff::db {

Result<int> SchemaVersion(Database& db) {
  KICKOFF_ASSIGN_OR_RETURN(Statement st, db.Prepare("PRAGMA user_version"));
  KICKOFF_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) {
    return Status::Internal("PRAGMA user_version returned no row");
  }
  return static_cast<int>(st.Int(0));
}

Status Migrate(Database& db, const std::vector<Migration>& migrations, int target) {
  for (size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      return Status::Internal(std::string("migration ") + migrations[i].name +
                              " is out of sequence (expected version " + std::to_string(i + 1) +
                              ")");
    }
  }
  const int latest = static_cast<int>(migrations.size());
  if (target < 0) {
    target = latest;
  }
  if (target > latest) {
    return Status::InvalidArgument("no migration " + std::to_string(target));
  }
  KICKOFF_ASSIGN_OR_RETURN(int current, SchemaVersion(db));
  if (current > latest) {
    return Status::FailedPrecondition(
        db.path() + ": database schema version " + std::to_string(current) +
        " is newer than this kickoff knows (up to " + std::to_string(latest) +
        "); it was written by a newer kickoff, use that one or a copy of an older backup");
  }
  for (int v = current + 1; v <= target; ++v) {
    const Migration& m = migrations[static_cast<size_t>(v - 1)];
    Transaction tx(db);
    KICKOFF_RETURN_IF_ERROR(tx.status());
    KICKOFF_RETURN_IF_ERROR(db.Exec(m.sql).WithPrefix(std::string("migration ") + m.name));
    KICKOFF_RETURN_IF_ERROR(db.Exec("PRAGMA user_version = " + std::to_string(v)));
    KICKOFF_RETURN_IF_ERROR(tx.Commit().WithPrefix(std::string("migration ") + m.name));
  }
  return Status::Ok();
}

Status MigrateToLatest(Database& db) { return Migrate(db, EmbeddedMigrations()); }

}  // namespace kickoff::db
