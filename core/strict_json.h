// Strict JSON reading for configs and request bodies.
//
// ParseStrictJson() parses text into nlohmann::json and, unlike the library's
// default, refuses duplicate object keys (naming their JSON pointer). Syntax
// errors carry the line and column.
//
// Diagnostics collects "<source>: <pointer>: <message>" errors so that a
// validator can report every problem of a file at once. ObjectReader walks one
// JSON object, reads typed members, and reports missing, mistyped and unknown
// keys with their JSON pointers. Neither type is thread-safe; both are cheap.
#ifndef KICKOFF_CORE_STRICT_JSON_H_
#define KICKOFF_CORE_STRICT_JSON_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace kickoff {

// Arrays and objects nest at most this deep in what ParseStrictJson accepts:
// plenty for every config and message, and it keeps the memory and time of a
// parse linear in the text.
inline constexpr size_t kMaxJsonDepth = 64;

// Parses text as JSON. On error the Status message is "<source>: ..." with the
// line and column of a syntax error, the JSON pointer of a duplicate key or
// of a number beyond a double's range (1e400), or the pointer where
// kMaxJsonDepth was passed.
Result<nlohmann::json> ParseStrictJson(std::string_view text, std::string_view source);

// Reads a whole file and parses it with ParseStrictJson; errors name the path.
Result<nlohmann::json> ReadStrictJsonFile(const std::string& path);

// Appends key to a JSON pointer, escaping '~' and '/' as RFC 6901 says.
std::string JsonPointerAppend(std::string_view pointer, std::string_view key);
std::string JsonPointerAppend(std::string_view pointer, size_t index);

// A JSON scalar as its type, or nullopt when it is another type (nothing is
// converted: "1" is no integer, 1.5 is no integer, 1 is a number).
std::optional<std::string> AsString(const nlohmann::json& v);
std::optional<bool> AsBool(const nlohmann::json& v);
std::optional<int64_t> AsInt(const nlohmann::json& v);
std::optional<double> AsNumber(const nlohmann::json& v);

class Diagnostics {
 public:
  explicit Diagnostics(std::string source) : source_(std::move(source)) {}

  // pointer "" is the whole document and is printed as "/".
  void Add(std::string_view pointer, std::string_view message);
  void AddAll(const Diagnostics& other);

  bool empty() const { return errors_.empty(); }
  const std::vector<std::string>& errors() const { return errors_; }
  const std::string& source() const { return source_; }
  // InvalidArgument with every error, one per line; ok when there are none.
  Status ToStatus() const;

 private:
  std::string source_;
  std::vector<std::string> errors_;
};

class ObjectReader {
 public:
  // Reports "must be an object" when value is not one; the reader then yields
  // nothing and every getter returns false / nullopt.
  ObjectReader(const nlohmann::json& value, std::string pointer, Diagnostics& diag);
  ObjectReader(const ObjectReader&) = delete;
  ObjectReader& operator=(const ObjectReader&) = delete;

  bool valid() const { return object_ != nullptr; }
  const std::string& pointer() const { return pointer_; }
  std::string PointerOf(std::string_view key) const { return JsonPointerAppend(pointer_, key); }
  bool Has(std::string_view key) const;

  // Each getter marks key as known. Required ones report a missing key; all
  // report a wrong type. They return whether *out was set.
  bool String(std::string_view key, std::string* out, bool required);
  bool Bool(std::string_view key, bool* out, bool required);
  bool Int(std::string_view key, int64_t* out, bool required);
  // Any JSON number (integer or not).
  bool Number(std::string_view key, double* out, bool required);
  // An integer >= 1 ("must be a positive integer" otherwise).
  bool PositiveInt(std::string_view key, int64_t* out, bool required);
  bool StringArray(std::string_view key, std::vector<std::string>* out, bool required);
  // The raw member (any type), for nested readers. nullptr when absent.
  const nlohmann::json* Member(std::string_view key, bool required);
  // A member that must be an object ("must be an object" otherwise; nullptr then).
  const nlohmann::json* Object(std::string_view key, bool required);

  // Reports every key that no getter asked for as "unknown key". Call last.
  void Finish();

 private:
  const nlohmann::json* Find(std::string_view key, bool required);

  const nlohmann::json* object_ = nullptr;
  std::string pointer_;
  Diagnostics& diag_;
  std::set<std::string, std::less<>> known_;
};

}  // namespace kickoff

#endif  // KICKOFF_CORE_STRICT_JSON_H_
