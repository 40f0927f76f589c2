#include "db/database.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

namespace kickoff::db {
namespace {

Status SqliteError(sqlite3* db, int rc, std::string_view what) {
  std::string m(what);
  m += ": ";
  m += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  int primary = rc & 0xff;
  switch (primary) {
    case SQLITE_CONSTRAINT:
      return Status::AlreadyExists(m);
    case SQLITE_FULL:
      return Status::ResourceExhausted(m);
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return Status::Corruption(m);
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Status::Unavailable(m);
    case SQLITE_CANTOPEN:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_PERM:
      return Status::IoError(m);
    default:
      return Status::Internal(m);
  }
}

}  // namespace

Statement::~Statement() {
  if (stmt_ != nullptr) {
    sqlite3_finalize(stmt_);
  }
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(other.stmt_), bind_error_(std::move(other.bind_error_)) {
  other.stmt_ = nullptr;
}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    if (stmt_ != nullptr) {
      sqlite3_finalize(stmt_);
    }
    db_ = other.db_;
    stmt_ = other.stmt_;
    bind_error_ = std::move(other.bind_error_);
    other.stmt_ = nullptr;
  }
  return *this;
}

Statement& Statement::Bind(int index, int64_t value) {
  int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK && bind_error_.ok()) {
    bind_error_ = SqliteError(db_, rc, "bind");
  }
  return *this;
}

Statement& Statement::Bind(int index, double value) {
  int rc = sqlite3_bind_double(stmt_, index, value);
  if (rc != SQLITE_OK && bind_error_.ok()) {
    bind_error_ = SqliteError(db_, rc, "bind");
  }
  return *this;
}

Statement& Statement::Bind(int index, std::string_view value) {
  int rc =
      sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
  if (rc != SQLITE_OK && bind_error_.ok()) {
    bind_error_ = SqliteError(db_, rc, "bind");
  }
  return *this;
}

Statement& Statement::Bind(int index, std::nullopt_t) {
  int rc = sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK && bind_error_.ok()) {
    bind_error_ = SqliteError(db_, rc, "bind");
  }
  return *this;
}

Result<bool> Statement::Step() {
  if (!bind_error_.ok()) {
    return bind_error_;
  }
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) {
    return true;
  }
  if (rc == SQLITE_DONE) {
    return false;
  }
  Status s = SqliteError(db_, rc, sqlite3_sql(stmt_));
  sqlite3_reset(stmt_);
  return s;
}

Status Statement::Run() {
  KICKOFF_ASSIGN_OR_RETURN(bool row, Step());
  (void)row;
  sqlite3_reset(stmt_);
  return Status::Ok();
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bind_error_ = Status::Ok();
}

bool Statement::IsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}
int64_t Statement::Int(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::Double(int column) const { return sqlite3_column_double(stmt_, column); }

std::string Statement::Text(int column) const {
  const unsigned char* p = sqlite3_column_text(stmt_, column);
  int n = sqlite3_column_bytes(stmt_, column);
  return p == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(p), n);
}

std::optional<int64_t> Statement::OptInt(int column) const {
  if (IsNull(column)) {
    return std::nullopt;
  }
  return Int(column);
}

std::optional<std::string> Statement::OptText(int column) const {
  if (IsNull(column)) {
    return std::nullopt;
  }
  return Text(column);
}

Database::~Database() {
  cache_.clear();
  sqlite3_close_v2(db_);
}

Result<std::unique_ptr<Database>> Database::Open(const std::string& path, Sync sync) {
  if (path != ":memory:") {
    // A new database is the owner's alone (SQLite gives its -wal and -shm
    // files the database file's mode); an existing one keeps its mode.
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd >= 0) {
      ::close(fd);
    }
  }
  sqlite3* raw = nullptr;
  int rc =
      sqlite3_open_v2(path.c_str(), &raw,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status s = SqliteError(raw, rc, "open " + path);
    sqlite3_close_v2(raw);
    return s;
  }
  std::unique_ptr<Database> db(new Database(raw, path));
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, 5000);
  Status s = db->Configure(sync);
  if (!s.ok()) {
    return s.WithPrefix(path);
  }
  return db;
}

Result<std::unique_ptr<Database>> Database::OpenReadOnly(const std::string& path) {
  sqlite3* raw = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    Status s = SqliteError(raw, rc, "open " + path + " for reading");
    sqlite3_close_v2(raw);
    return rc == SQLITE_CANTOPEN ? Status::NotFound(s.message()) : s;
  }
  std::unique_ptr<Database> db(new Database(raw, path));
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, 5000);
  // Fails on a file that is not a database.
  if (Status s = db->Exec("SELECT count(*) FROM sqlite_schema"); !s.ok()) {
    return s.WithPrefix(path);
  }
  return db;
}

Status Database::Configure(Sync sync) {
  KICKOFF_RETURN_IF_ERROR(Exec("PRAGMA foreign_keys = ON"));
  if (path_ != ":memory:") {
    KICKOFF_ASSIGN_OR_RETURN(Statement wal, Prepare("PRAGMA journal_mode = WAL"));
    KICKOFF_ASSIGN_OR_RETURN(bool row, wal.Step());
    if (!row || wal.Text(0) != "wal") {
      return Status::IoError("cannot switch to WAL mode");
    }
  }
  KICKOFF_RETURN_IF_ERROR(
      Exec(sync == Sync::kFull ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL"));
  // Fails on a file that is not a database.
  return Exec("SELECT count(*) FROM sqlite_schema");
}

Status Database::Exec(std::string_view sql) {
  std::string s(sql);
  char* err = nullptr;
  int rc = sqlite3_exec(db_, s.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string m = err != nullptr ? err : sqlite3_errstr(rc);
    sqlite3_free(err);
    Status st = SqliteError(nullptr, rc, "");
    return Status(st.code(), m);
  }
  return Status::Ok();
}

Result<Statement> Database::Prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) {
    return SqliteError(db_, rc, "prepare " + std::string(sql));
  }
  return Statement(db_, stmt);
}

Result<ScopedStatement> Database::Prepared(const std::string& sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) {
    KICKOFF_ASSIGN_OR_RETURN(Statement st, Prepare(sql));
    it = cache_.emplace(sql, std::make_unique<Statement>(std::move(st))).first;
  }
  it->second->Reset();
  return ScopedStatement(it->second.get());
}

Result<std::vector<std::string>> Database::QueryPlan(std::string_view sql) {
  KICKOFF_ASSIGN_OR_RETURN(Statement st, Prepare("EXPLAIN QUERY PLAN " + std::string(sql)));
  std::vector<std::string> plan;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) {
      return plan;
    }
    plan.push_back(st.Text(3));
  }
}

void Database::TraceStatements(std::function<void(const std::string&)> hook) {
  trace_ = std::move(hook);
  if (!trace_) {
    sqlite3_trace_v2(db_, 0, nullptr, nullptr);
    return;
  }
  sqlite3_trace_v2(
      db_, SQLITE_TRACE_STMT,
      [](unsigned, void* self, void* stmt, void*) {
        const char* sql = sqlite3_sql(static_cast<sqlite3_stmt*>(stmt));
        static_cast<Database*>(self)->trace_(sql != nullptr ? sql : "");
        return 0;
      },
      this);
}

int64_t Database::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }
int Database::Changes() const { return sqlite3_changes(db_); }
bool Database::InTransaction() const { return sqlite3_get_autocommit(db_) == 0; }

Transaction::Transaction(Database& db) : db_(db) { begin_ = db_.Exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (begin_.ok() && !done_) {
    (void)db_.Exec("ROLLBACK");
  }
}

Status Transaction::Commit() {
  if (!begin_.ok()) {
    return begin_;
  }
  Status s = db_.Exec("COMMIT");
  if (s.ok()) {
    done_ = true;
  }
  return s;
}

}  // namespace kickoff::db
