// The small field readers and writers the messages (core/messages.h) share:
// for messages*.cc only, not an interface of its own.
#ifndef KICKOFF_CORE_MESSAGE_FIELDS_H_
#define KICKOFF_CORE_MESSAGE_FIELDS_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "core/enums.h"
#include "core/strict_json.h"

namespace kickoff::msg::fields {

using nlohmann::json;

// A free-form object member: copied when present (and an object).
inline void ReadObject(ObjectReader& r, std::string_view key, json* out) {
  if (const json* j = r.Object(key, false); j != nullptr) {
    *out = *j;
  }
}

// Two optional non-negative integers that come as a pair.
inline void ReadPair(ObjectReader& r, Diagnostics& diag, const char* a, const char* b,
                     std::optional<int64_t>* va, std::optional<int64_t>* vb) {
  for (auto [key, out] : {std::pair{a, va}, std::pair{b, vb}}) {
    int64_t v = 0;
    if (r.Int(key, &v, false)) {
      if (v < 0) {
        diag.Add(r.PointerOf(key), "must not be negative");
      } else {
        *out = v;
      }
    }
  }
  if (va->has_value() != vb->has_value()) {
    diag.Add(r.pointer(), std::string("\"") + a + "\" and \"" + b + "\" come together");
  }
}

// An optional "sampling" member: pass (the default, and what every message
// before samplings meant) or possession.
inline void ReadSamplingField(ObjectReader& r, Diagnostics& diag, Sampling* out) {
  std::string name;
  if (r.String("sampling", &name, false)) {
    if (std::optional<Sampling> m = ParseSampling(name)) {
      *out = *m;
    } else {
      diag.Add(r.PointerOf("sampling"), "must be pass or possession, not \"" + name + "\"");
    }
  }
}

inline void NonNegative(ObjectReader& r, Diagnostics& diag, std::string_view key, int64_t* out,
                        bool required) {
  if (r.Int(key, out, required) && *out < 0) {
    diag.Add(r.PointerOf(key), "must not be negative");
  }
}

// A member that may be null: nullopt then (and when absent).
inline void NullableInt(ObjectReader& r, std::string_view key, std::optional<int64_t>* out,
                        bool required) {
  const json* j = r.Member(key, required);
  int64_t v = 0;
  if (j != nullptr && !j->is_null() && r.Int(key, &v, true)) {
    *out = v;
  }
}

inline void NullableString(ObjectReader& r, std::string_view key, std::optional<std::string>* out,
                           bool required) {
  const json* j = r.Member(key, required);
  std::string v;
  if (j != nullptr && !j->is_null() && r.String(key, &v, true)) {
    *out = std::move(v);
  }
}

inline void NullableNumber(ObjectReader& r, std::string_view key, std::optional<double>* out,
                           bool required) {
  const json* j = r.Member(key, required);
  double v = 0;
  if (j != nullptr && !j->is_null() && r.Number(key, &v, true)) {
    *out = v;
  }
}

template <class T>
inline json OrNull(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace kickoff::msg::fields

#endif  // KICKOFF_CORE_MESSAGE_FIELDS_H_
