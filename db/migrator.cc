#include <string>
#include <string_view>

#include "core/failpoint.h"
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

namespace {

// The first line of a migration that drops and recreates a table others
// refer to (SQLite's way to change a constraint): it runs with foreign keys
// off, as SQLite's procedure for such changes says, and every reference is
// checked before it commits.
constexpr std::string_view kRebuildMarker = "-- kickoff: rebuilds tables";

Status ApplyInTransaction(Database& db, const Migration& m, int version, bool rebuild) {
  Transaction tx(db);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  KICKOFF_RETURN_IF_ERROR(db.Exec(m.sql));
  if (rebuild) {
    KICKOFF_ASSIGN_OR_RETURN(Statement check, db.Prepare("PRAGMA foreign_key_check"));
    KICKOFF_ASSIGN_OR_RETURN(bool broken, check.Step());
    if (broken) {
      return Status::Internal("a reference broke: table " + check.Text(0) + " row " +
                              std::to_string(check.Int(1)) + " refers to a missing row of " +
                              check.Text(2));
    }
  }
  KICKOFF_RETURN_IF_ERROR(db.Exec("PRAGMA user_version = " + std::to_string(version)));
  KICKOFF_FAILPOINT("kickoffd.migrate.before_commit");
  return tx.Commit();
}

Status Apply(Database& db, const Migration& m, int version) {
  const bool rebuild = std::string_view(m.sql).substr(0, kRebuildMarker.size()) == kRebuildMarker;
  if (rebuild) {
    KICKOFF_RETURN_IF_ERROR(db.Exec("PRAGMA foreign_keys = OFF"));
  }
  Status s = ApplyInTransaction(db, m, version, rebuild);
  if (rebuild) {
    Status on = db.Exec("PRAGMA foreign_keys = ON");
    if (s.ok()) {
      s = on;
    }
  }
  return s.WithPrefix(std::string("migration ") + m.name);
}

}  // namespace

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
    KICKOFF_RETURN_IF_ERROR(Apply(db, migrations[static_cast<size_t>(v - 1)], v));
  }
  return Status::Ok();
}

Status MigrateToLatest(Database& db) { return Migrate(db, EmbeddedMigrations()); }

}  // namespace kickoff::db
