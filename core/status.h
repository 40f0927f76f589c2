// Status and Result<T>: the error vocabulary of every kickoff library.
//
// A Status is either ok or a code plus a human-readable message that says
// what failed and where (file, line, JSON pointer). Libraries return Status or
// Result<T>; errors of third-party libraries (SQLite, JSON, Asio, processes)
// are converted where the wrapper owns that library. Exceptions only reach
// main() or the top of a coroutine. Both types are values: cheap to move,
// safe to copy, no thread affinity.
#ifndef KICKOFF_CORE_STATUS_H_
#define KICKOFF_CORE_STATUS_H_

#include <cassert>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace kickoff {

// Closed set of error kinds. The numeric values are not stored anywhere.
enum class StatusCode {
  kOk,
  kInvalidArgument,     // bad input: config, request body, flag
  kNotFound,            // no such batch, task, file
  kAlreadyExists,       // a unique name or key is taken
  kFailedPrecondition,  // state does not allow it: stale attempt, finished batch
  kPermissionDenied,    // bad or missing token
  kResourceExhausted,   // disk full, body too large, no free port
  kCorruption,          // damaged log, database or upload
  kIoError,             // the OS said no
  kUnavailable,         // a peer is not reachable (yet)
  kCancelled,           // stopped on request
  kInternal,            // a bug or an impossible library error
};

std::string_view StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string m) {
    return {StatusCode::kInvalidArgument, std::move(m)};
  }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status AlreadyExists(std::string m) { return {StatusCode::kAlreadyExists, std::move(m)}; }
  static Status FailedPrecondition(std::string m) {
    return {StatusCode::kFailedPrecondition, std::move(m)};
  }
  static Status PermissionDenied(std::string m) {
    return {StatusCode::kPermissionDenied, std::move(m)};
  }
  static Status ResourceExhausted(std::string m) {
    return {StatusCode::kResourceExhausted, std::move(m)};
  }
  static Status Corruption(std::string m) { return {StatusCode::kCorruption, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
  static Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "ok" or "<code name>: <message>".
  std::string ToString() const;

  // Returns a copy whose message is "<prefix>: <message>".
  Status WithPrefix(std::string_view prefix) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// A value or the Status that says why there is none. Never holds an ok Status.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Status status) : data_(std::move(status)) {  // NOLINT: implicit by design
    assert(!std::get<Status>(data_).ok() && "Result built from an ok Status");
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  const Status& status() const {
    static const Status kOkStatus;
    return ok() ? kOkStatus : std::get<Status>(data_);
  }
  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace kickoff

// Returns the Status of expr from the enclosing function when it is not ok.
#define KICKOFF_RETURN_IF_ERROR(expr)           \
  do {                                          \
    ::kickoff::Status kickoff_status_ = (expr); \
    if (!kickoff_status_.ok()) {                \
      return kickoff_status_;                   \
    }                                           \
  } while (false)

#define KICKOFF_CONCAT_INNER_(a, b) a##b
#define KICKOFF_CONCAT_(a, b) KICKOFF_CONCAT_INNER_(a, b)

// KICKOFF_ASSIGN_OR_RETURN(auto x, Foo()): declares x from a Result or returns its Status.
#define KICKOFF_ASSIGN_OR_RETURN(decl, expr) \
  KICKOFF_ASSIGN_OR_RETURN_IMPL_(KICKOFF_CONCAT_(kickoff_result_, __LINE__), decl, expr)
#define KICKOFF_ASSIGN_OR_RETURN_IMPL_(tmp, decl, expr) \
  auto tmp = (expr);                                    \
  if (!tmp.ok()) {                                      \
    return tmp.status();                                \
  }                                                     \
  decl = std::move(tmp).value()

#endif  // KICKOFF_CORE_STATUS_H_
