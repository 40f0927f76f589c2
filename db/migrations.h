// Schema migrations: db/migrations/NNNN_name.sql, embedded at build time.
//
// Migrations are append-only: a released file is never edited; a change to
// the schema is a new file with the next number. Migrate() applies the
// missing ones in order, each in its own transaction together with
// `PRAGMA user_version = N`, so a crash leaves the database at a whole
// version. A database whose user_version is above the last migration this
// binary knows was written by a newer kickoff and is refused.
#ifndef KICKOFF_DB_MIGRATIONS_H_
#define KICKOFF_DB_MIGRATIONS_H_

#include <vector>

#include "core/status.h"
#include "db/database.h"

namespace kickoff::db {

struct Migration {
  int version;       // NNNN, from 1, without gaps
  const char* name;  // "0001_initial"
  const char* sql;
};

// Every migration in db/migrations/, in version order (generated code).
const std::vector<Migration>& EmbeddedMigrations();

// The database's PRAGMA user_version.
Result<int> SchemaVersion(Database& db);

// Applies migrations up to target (-1: the last of `migrations`).
// FailedPrecondition when the database is newer than `migrations`.
Status Migrate(Database& db, const std::vector<Migration>& migrations, int target = -1);

// Migrate(db, EmbeddedMigrations()).
Status MigrateToLatest(Database& db);

}  // namespace kickoff::db

#endif  // KICKOFF_DB_MIGRATIONS_H_
