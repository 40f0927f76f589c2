#include "core/strict_json.h"

#include <fstream>
#include <limits>
#include <sstream>

namespace kickoff {
namespace {

using nlohmann::json;

// A SAX handler that builds the DOM like nlohmann's own, but stops at the
// first duplicate key (the library would silently keep the last value).
class StrictDomBuilder {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  explicit StrictDomBuilder(json& root) : root_(root) {}

  bool null() { return Put(nullptr); }
  bool boolean(bool v) { return Put(v); }
  bool number_integer(number_integer_t v) { return Put(v); }
  bool number_unsigned(number_unsigned_t v) { return Put(v); }
  bool number_float(number_float_t v, const string_t&) { return Put(v); }
  bool string(string_t& v) { return Put(v); }
  bool binary(binary_t& v) { return Put(json::binary(v)); }

  bool start_object(std::size_t) { return StartContainer(json::object()); }
  bool key(string_t& k) {
    Frame& f = stack_.back();
    if (f.value->contains(k)) {
      error_ = JsonPointerAppend(f.pointer, k) + ": duplicate key";
      return false;
    }
    key_ = k;
    return true;
  }
  bool end_object() {
    stack_.pop_back();
    return true;
  }
  bool start_array(std::size_t) { return StartContainer(json::array()); }
  bool end_array() {
    stack_.pop_back();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& ex) {
    std::string what = ex.what();
    // Drop the library's "[json.exception.parse_error.101] " tag.
    if (auto pos = what.find("] "); !what.empty() && what[0] == '[' && pos != std::string::npos) {
      what = what.substr(pos + 2);
    }
    // A number past a double's range is no syntax error and has no
    // position in the library's message: it is named by where it stands.
    if (ex.id == kNumberOverflow) {
      const std::string pointer = PendingPointer();
      what = (pointer.empty() ? "/" : pointer) + ": " + what + " (beyond the range of a double)";
    }
    error_ = what;
    return false;
  }

  const std::string& error() const { return error_; }

 private:
  // nlohmann's out_of_range.406, "number overflow parsing '1e400'".
  static constexpr int kNumberOverflow = 406;

  struct Frame {
    json* value;
    std::string pointer;
  };

  bool StartContainer(json empty) {
    std::string pointer = PendingPointer();
    if (stack_.size() >= kMaxJsonDepth) {
      // Before the pointers of deeper levels cost memory and time quadratic in the depth.
      error_ = (pointer.empty() ? "/" : pointer) + ": nested deeper than " +
               std::to_string(kMaxJsonDepth) + " levels";
      return false;
    }
    Put(std::move(empty));
    stack_.push_back({last_, std::move(pointer)});
    return true;
  }

  // The pointer the next value will have.
  std::string PendingPointer() const {
    if (stack_.empty()) {
      return "";
    }
    const Frame& f = stack_.back();
    if (f.value->is_object()) {
      return JsonPointerAppend(f.pointer, key_);
    }
    return JsonPointerAppend(f.pointer, f.value->size());
  }

  template <typename V>
  bool Put(V&& v) {
    if (stack_.empty()) {
      root_ = json(std::forward<V>(v));
      last_ = &root_;
      return true;
    }
    json* parent = stack_.back().value;
    if (parent->is_object()) {
      last_ = &((*parent)[key_] = json(std::forward<V>(v)));
    } else {
      parent->push_back(json(std::forward<V>(v)));
      last_ = &parent->back();
    }
    return true;
  }

  json& root_;
  std::vector<Frame> stack_;
  std::string key_;
  json* last_ = nullptr;
  std::string error_;
};

std::string_view TypeName(const json& j) {
  if (j.is_number_integer()) {
    return "integer";
  }
  if (j.is_number_float()) {
    return "number";
  }
  return j.type_name();
}

}  // namespace

Result<json> ParseStrictJson(std::string_view text, std::string_view source) {
  json root;
  StrictDomBuilder builder(root);
  bool ok = json::sax_parse(text.begin(), text.end(), &builder, json::input_format_t::json,
                            /*strict=*/true, /*ignore_comments=*/false);
  if (!ok) {
    return Status::InvalidArgument(std::string(source) + ": " + builder.error());
  }
  return root;
}

Result<json> ReadStrictJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status::NotFound(path + ": cannot open file");
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) {
    return Status::IoError(path + ": read error");
  }
  return ParseStrictJson(buf.str(), path);
}

std::optional<std::string> AsString(const json& v) {
  return v.is_string() ? std::optional<std::string>(v.get<std::string>()) : std::nullopt;
}

std::optional<bool> AsBool(const json& v) {
  return v.is_boolean() ? std::optional<bool>(v.get<bool>()) : std::nullopt;
}

std::optional<int64_t> AsInt(const json& v) {
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    return u <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max())
               ? std::optional<int64_t>(static_cast<int64_t>(u))
               : std::nullopt;
  }
  return v.is_number_integer() ? std::optional<int64_t>(v.get<int64_t>()) : std::nullopt;
}

std::optional<double> AsNumber(const json& v) {
  return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
}

std::string JsonPointerAppend(std::string_view pointer, std::string_view key) {
  std::string out(pointer);
  out += '/';
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string JsonPointerAppend(std::string_view pointer, size_t index) {
  return std::string(pointer) + "/" + std::to_string(index);
}

void Diagnostics::Add(std::string_view pointer, std::string_view message) {
  std::string e = source_;
  e += ": ";
  e += pointer.empty() ? std::string_view("/") : pointer;
  e += ": ";
  e += message;
  errors_.push_back(std::move(e));
}

void Diagnostics::AddAll(const Diagnostics& other) {
  errors_.insert(errors_.end(), other.errors_.begin(), other.errors_.end());
}

Status Diagnostics::ToStatus() const {
  if (errors_.empty()) {
    return Status::Ok();
  }
  std::string m;
  for (const auto& e : errors_) {
    if (!m.empty()) {
      m += '\n';
    }
    m += e;
  }
  return Status::InvalidArgument(std::move(m));
}

ObjectReader::ObjectReader(const json& value, std::string pointer, Diagnostics& diag)
    : pointer_(std::move(pointer)), diag_(diag) {
  if (value.is_object()) {
    object_ = &value;
  } else {
    diag_.Add(pointer_, "must be an object, not " + std::string(TypeName(value)));
  }
}

bool ObjectReader::Has(std::string_view key) const {
  return object_ != nullptr && object_->find(key) != object_->end();
}

const json* ObjectReader::Find(std::string_view key, bool required) {
  if (object_ == nullptr) {
    return nullptr;
  }
  known_.emplace(key);
  auto it = object_->find(key);
  if (it == object_->end()) {
    if (required) {
      diag_.Add(pointer_, "missing key \"" + std::string(key) + "\"");
    }
    return nullptr;
  }
  return &*it;
}

bool ObjectReader::String(std::string_view key, std::string* out, bool required) {
  const json* j = Find(key, required);
  if (j == nullptr) {
    return false;
  }
  if (!j->is_string()) {
    diag_.Add(PointerOf(key), "must be a string, not " + std::string(TypeName(*j)));
    return false;
  }
  *out = j->get<std::string>();
  return true;
}

bool ObjectReader::Bool(std::string_view key, bool* out, bool required) {
  const json* j = Find(key, required);
  if (j == nullptr) {
    return false;
  }
  if (!j->is_boolean()) {
    diag_.Add(PointerOf(key), "must be true or false, not " + std::string(TypeName(*j)));
    return false;
  }
  *out = j->get<bool>();
  return true;
}

bool ObjectReader::Int(std::string_view key, int64_t* out, bool required) {
  const json* j = Find(key, required);
  if (j == nullptr) {
    return false;
  }
  if (!j->is_number_integer() ||
      (j->is_number_unsigned() && j->get<uint64_t>() > static_cast<uint64_t>(INT64_MAX))) {
    diag_.Add(PointerOf(key), "must be an integer, not " + std::string(TypeName(*j)));
    return false;
  }
  *out = j->get<int64_t>();
  return true;
}

bool ObjectReader::Number(std::string_view key, double* out, bool required) {
  const json* j = Find(key, required);
  if (j == nullptr) {
    return false;
  }
  if (!j->is_number()) {
    diag_.Add(PointerOf(key), "must be a number, not " + std::string(TypeName(*j)));
    return false;
  }
  *out = j->get<double>();
  return true;
}

bool ObjectReader::PositiveInt(std::string_view key, int64_t* out, bool required) {
  const json* j = Find(key, required);
  if (j == nullptr) {
    return false;
  }
  if (!j->is_number_integer() || j->get<int64_t>() < 1 ||
      (j->is_number_unsigned() && j->get<uint64_t>() > static_cast<uint64_t>(INT64_MAX))) {
    diag_.Add(PointerOf(key), "must be a positive integer");
    return false;
  }
  *out = j->get<int64_t>();
  return true;
}

bool ObjectReader::StringArray(std::string_view key, std::vector<std::string>* out, bool required) {
  const json* j = Find(key, required);
  if (j == nullptr) {
    return false;
  }
  if (!j->is_array()) {
    diag_.Add(PointerOf(key), "must be an array of strings, not " + std::string(TypeName(*j)));
    return false;
  }
  std::vector<std::string> values;
  bool good = true;
  for (size_t i = 0; i < j->size(); ++i) {
    const json& e = (*j)[i];
    if (!e.is_string()) {
      diag_.Add(JsonPointerAppend(PointerOf(key), i),
                "must be a string, not " + std::string(TypeName(e)));
      good = false;
      continue;
    }
    values.push_back(e.get<std::string>());
  }
  if (good) {
    *out = std::move(values);
  }
  return good;
}

const json* ObjectReader::Member(std::string_view key, bool required) {
  return Find(key, required);
}

const json* ObjectReader::Object(std::string_view key, bool required) {
  const json* j = Find(key, required);
  if (j != nullptr && !j->is_object()) {
    diag_.Add(PointerOf(key), "must be an object, not " + std::string(TypeName(*j)));
    return nullptr;
  }
  return j;
}

void ObjectReader::Finish() {
  if (object_ == nullptr) {
    return;
  }
  for (const auto& [k, v] : object_->items()) {
    if (known_.find(k) == known_.end()) {
      diag_.Add(PointerOf(k), "unknown key");
    }
  }
}

}  // namespace kickoff
