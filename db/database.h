// Database: one SQLite connection, its prepared statements and transactions.
//
// Owns the sqlite3 handle (not copyable). Every SQLite error is converted to
// a Status here, with the SQL's own message. A Database is used by one thread
// at a time; the coordinator gives the store its own thread or a strand.
// Open() sets WAL mode, foreign keys, a busy timeout and the synchronous
// setting (Sync): with kFull (the default) a transaction is on stable
// storage when its commit returns, so a committed completion survives a
// power cut; with kNormal it survives a crash of the process (SIGKILL), and
// a power cut may lose the last transactions but never corrupts the file.
// The README's Reliability section has the cost of each (store_bench).
#ifndef KICKOFF_DB_DATABASE_H_
#define KICKOFF_DB_DATABASE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace kickoff::db {

class Statement {
 public:
  Statement() = default;
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Bind by 1-based index. Return *this so binds chain.
  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<int64_t>(value)); }
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view value);
  Statement& Bind(int index, const char* value) { return Bind(index, std::string_view(value)); }
  Statement& Bind(int index, const std::string& value) {
    return Bind(index, std::string_view(value));
  }
  Statement& Bind(int index, std::nullopt_t);
  template <typename T>
  Statement& Bind(int index, const std::optional<T>& value) {
    return value ? Bind(index, *value) : Bind(index, std::nullopt);
  }

  // Advances: true when a row is ready, false when done.
  Result<bool> Step();
  // Runs to completion, expecting no rows.
  Status Run();
  // Resets and clears bindings so the statement can run again.
  void Reset();

  bool IsNull(int column) const;
  int64_t Int(int column) const;
  double Double(int column) const;
  std::string Text(int column) const;
  std::optional<int64_t> OptInt(int column) const;
  std::optional<std::string> OptText(int column) const;

 private:
  friend class Database;
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}

  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  Status bind_error_;
};

// A cached statement in use: reset (and its read snapshot released) when the
// handle goes out of scope. Move-only; valid while its Database lives.
class ScopedStatement {
 public:
  explicit ScopedStatement(Statement* s) : s_(s) {}
  ~ScopedStatement() {
    if (s_ != nullptr) {
      s_->Reset();
    }
  }
  ScopedStatement(ScopedStatement&& o) noexcept : s_(o.s_) { o.s_ = nullptr; }
  ScopedStatement& operator=(ScopedStatement&&) = delete;
  ScopedStatement(const ScopedStatement&) = delete;
  ScopedStatement& operator=(const ScopedStatement&) = delete;

  Statement* operator->() { return s_; }
  Statement& operator*() { return *s_; }

 private:
  Statement* s_;
};

class Database {
 public:
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  enum class Sync { kFull, kNormal };  // PRAGMA synchronous
  // Opens (creating if missing) the database at path; ":memory:" works.
  static Result<std::unique_ptr<Database>> Open(const std::string& path, Sync sync = Sync::kFull);
  // Opens an existing database for reading only (SQLITE_OPEN_READONLY; a
  // write is an error). NotFound when path does not exist.
  static Result<std::unique_ptr<Database>> OpenReadOnly(const std::string& path);

  // Runs one or more statements without results.
  Status Exec(std::string_view sql);
  Result<Statement> Prepare(std::string_view sql);
  // Like Prepare, but the statement is compiled once per connection and
  // reused. The same sql must not be in use twice at once.
  Result<ScopedStatement> Prepared(const std::string& sql);

  // The rows of EXPLAIN QUERY PLAN for sql (their detail column: "SEARCH
  // tasks USING INDEX tasks_ready (kind=?)"), its placeholders unbound.
  Result<std::vector<std::string>> QueryPlan(std::string_view sql);
  // Calls hook with the text of every statement as it starts to run (its
  // placeholders as written), until called again with an empty hook: for
  // tests of what a code path asks the database.
  void TraceStatements(std::function<void(const std::string&)> hook);

  int64_t LastInsertRowId() const;
  int Changes() const;
  bool InTransaction() const;
  const std::string& path() const { return path_; }

 private:
  Database(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  // The pragmas Open() promises.
  Status Configure(Sync sync);
  sqlite3* db_;
  std::string path_;
  // Declared after db_ so statements are finalized before the handle closes.
  std::unordered_map<std::string, std::unique_ptr<Statement>> cache_;
  std::function<void(const std::string&)> trace_;
};

// RAII transaction: BEGIN IMMEDIATE on construction (so that a writer never
// fails half way with SQLITE_BUSY on upgrade), ROLLBACK on destruction unless
// Commit() succeeded.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  // The status of BEGIN; check it before using the transaction.
  const Status& status() const { return begin_; }
  Status Commit();

 private:
  Database& db_;
  Status begin_;
  bool done_ = false;
};

}  // namespace kickoff::db

#endif  // KICKOFF_DB_DATABASE_H_
