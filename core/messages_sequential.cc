// The read API's view of a sequential test (core/messages.h, SequentialView).
#include "core/message_fields.h"
#include "core/messages.h"

namespace kickoff::msg {
namespace {

using nlohmann::json;
using namespace fields;  // NOLINT: the shared field readers

json EstimateJson(const SequentialView::Estimate& e) {
  return {{"value", e.value}, {"low", e.low}, {"high", e.high}};
}

void ReadEstimate(ObjectReader& r, Diagnostics& diag, std::string_view key,
                  SequentialView::Estimate* out) {
  const json* j = r.Object(key, false);
  if (j == nullptr) {
    return;
  }
  ObjectReader er(*j, r.PointerOf(key), diag);
  er.Number("value", &out->value, true);
  er.Number("low", &out->low, true);
  er.Number("high", &out->high, true);
}

void ReadCounts(ObjectReader& r, Diagnostics& diag, std::vector<int64_t>* out) {
  const json* j = r.Member("counts", false);
  if (j == nullptr) {
    return;
  }
  if (!j->is_array() || (!j->empty() && j->size() != 3 && j->size() != 5)) {
    diag.Add(r.PointerOf("counts"), "must be an array of 3 or 5 counts");
    return;
  }
  for (size_t i = 0; i < j->size(); ++i) {
    const std::optional<int64_t> c = AsInt((*j)[i]);
    if (!c || *c < 0) {
      diag.Add(JsonPointerAppend(r.PointerOf("counts"), i), "must be a non-negative integer");
      return;
    }
    out->push_back(*c);
  }
}

}  // namespace

json SequentialView::ToJson() const {
  json j = {{"test", test},
            {"candidate", candidate},
            {"baseline", baseline},
            {"model", model},
            {"h0", h0},
            {"h1", h1},
            {"alpha", alpha},
            {"beta", beta},
            {"llr", llr},
            {"lower", lower},
            {"upper", upper},
            {"units", units},
            {"units_planned", units_planned},
            {"matches_counted", matches_counted},
            {"matches_planned", matches_planned},
            {"matches_completed", OrNull(matches_completed)},
            {"verdict", verdict},
            {"decision_llr", OrNull(decision_llr)},
            {"decision_units", OrNull(decision_units)},
            {"decision_matches", OrNull(decision_matches)},
            {"llr_path", llr_path}};
  if (test == "head_to_head") {
    j["elo_model"] = elo_model;
    j["counts"] = counts;
    j["wins"] = wins;
    j["draws"] = draws;
    j["losses"] = losses;
    j["elo"] = EstimateJson(elo);
    j["nelo"] = EstimateJson(nelo);
    j["los"] = los;
  } else {
    j["goals"] = EstimateJson(goals);
  }
  return j;
}

std::optional<SequentialView> SequentialView::FromJson(const json& j, const std::string& pointer,
                                                       Diagnostics& diag) {
  ObjectReader r(j, pointer, diag);
  if (!r.valid()) {
    return std::nullopt;
  }
  SequentialView v;
  if (r.String("test", &v.test, true) && v.test != "head_to_head" && v.test != "common_opponents") {
    diag.Add(r.PointerOf("test"), "must be head_to_head or common_opponents");
  }
  r.String("candidate", &v.candidate, true);
  r.String("baseline", &v.baseline, true);
  r.String("model", &v.model, true);
  r.String("elo_model", &v.elo_model, false);
  for (auto [key, out] :
       {std::pair{"h0", &v.h0}, std::pair{"h1", &v.h1}, std::pair{"alpha", &v.alpha},
        std::pair{"beta", &v.beta}, std::pair{"llr", &v.llr}, std::pair{"lower", &v.lower},
        std::pair{"upper", &v.upper}}) {
    r.Number(key, out, true);
  }
  for (auto [key, out] :
       {std::pair{"units", &v.units}, std::pair{"units_planned", &v.units_planned},
        std::pair{"matches_counted", &v.matches_counted},
        std::pair{"matches_planned", &v.matches_planned}}) {
    NonNegative(r, diag, key, out, true);
  }
  if (const json* m = r.Member("matches_completed", false); m != nullptr && !m->is_null()) {
    int64_t n = 0;
    NonNegative(r, diag, "matches_completed", &n, true);
    v.matches_completed = n;
  }
  ReadCounts(r, diag, &v.counts);
  for (auto [key, out] :
       {std::pair{"wins", &v.wins}, std::pair{"draws", &v.draws}, std::pair{"losses", &v.losses}}) {
    NonNegative(r, diag, key, out, false);
  }
  ReadEstimate(r, diag, "elo", &v.elo);
  ReadEstimate(r, diag, "nelo", &v.nelo);
  r.Number("los", &v.los, false);
  ReadEstimate(r, diag, "goals", &v.goals);
  if (r.String("verdict", &v.verdict, true) && !v.verdict.empty() && v.verdict != "H0" &&
      v.verdict != "H1" && v.verdict != "inconclusive") {
    diag.Add(r.PointerOf("verdict"), "must be H0, H1, inconclusive or empty");
  }
  NullableNumber(r, "decision_llr", &v.decision_llr, false);
  NullableInt(r, "decision_units", &v.decision_units, false);
  NullableInt(r, "decision_matches", &v.decision_matches, false);
  if (const json* path = r.Member("llr_path", false)) {
    for (size_t i = 0; path->is_array() && i < path->size(); ++i) {
      const std::optional<double> llr = AsNumber((*path)[i]);
      if (!llr) {
        diag.Add(JsonPointerAppend(r.PointerOf("llr_path"), i), "must be a number");
        break;
      }
      v.llr_path.push_back(*llr);
    }
    if (!path->is_array()) {
      diag.Add(r.PointerOf("llr_path"), "must be an array of numbers");
    }
  }
  return v;
}

}  // namespace kickoff::msg
