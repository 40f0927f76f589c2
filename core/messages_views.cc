// The read API's views of core/messages.h: submissions, batch lists and
// statuses, results, datasets, models.
#include <algorithm>
#include <set>
#include <tuple>

#include "core/message_fields.h"
#include "core/messages.h"

namespace kickoff::msg {

using nlohmann::json;
using namespace fields;  // NOLINT: the shared field readers

json Submitted::ToJson() const {
  return {{"id", id}, {"name", name}, {"matches", matches}, {"label", OrNull(label)}};
}

Result<Submitted> Submitted::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  Submitted s;
  r.PositiveInt("id", &s.id, true);
  r.String("name", &s.name, true);
  NonNegative(r, diag, "matches", &s.matches, true);
  NullableString(r, "label", &s.label, false);
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return s;
}

std::string BatchRow::State() const {
  return cancelled ? "cancelled" : (finished_at ? "finished" : "running");
}

json BatchList::ToJson() const {
  json rows = json::array();
  for (const BatchRow& b : batches) {
    rows.push_back({{"id", b.id},
                    {"name", b.name},
                    {"label", OrNull(b.label)},
                    {"created_at", b.created_at},
                    {"finished_at", OrNull(b.finished_at)},
                    {"cancelled", b.cancelled},
                    {"matches", b.matches},
                    {"matches_planned", b.matches_planned},
                    {"matches_done", b.matches_done},
                    {"matches_failed", b.matches_failed},
                    {"matches_per_hour", OrNull(b.matches_per_hour)},
                    {"eta_seconds", OrNull(b.eta_seconds)},
                    {"null_test", b.null_test}});
  }
  return {{"batches", rows}};
}

Result<BatchList> BatchList::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  BatchList list;
  const json* rows = r.Member("batches", true);
  if (rows != nullptr && !rows->is_array()) {
    diag.Add("/batches", "must be an array");
  } else if (rows != nullptr) {
    for (size_t i = 0; i < rows->size(); ++i) {
      ObjectReader br((*rows)[i], JsonPointerAppend("/batches", i), diag);
      BatchRow b;
      br.PositiveInt("id", &b.id, true);
      br.String("name", &b.name, true);
      NullableString(br, "label", &b.label, false);
      br.Int("created_at", &b.created_at, false);
      NullableInt(br, "finished_at", &b.finished_at, false);
      br.Bool("cancelled", &b.cancelled, false);
      NonNegative(br, diag, "matches", &b.matches, true);
      b.matches_planned = b.matches;
      NonNegative(br, diag, "matches_planned", &b.matches_planned, false);
      NonNegative(br, diag, "matches_done", &b.matches_done, true);
      NonNegative(br, diag, "matches_failed", &b.matches_failed, false);
      NullableNumber(br, "matches_per_hour", &b.matches_per_hour, false);
      NullableNumber(br, "eta_seconds", &b.eta_seconds, false);
      br.Bool("null_test", &b.null_test, false);
      list.batches.push_back(std::move(b));
    }
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return list;
}

namespace {

json CountsJson(const TaskCounts& c) {
  return {{"queued", c.queued}, {"leased", c.leased},       {"done", c.done},
          {"failed", c.failed}, {"cancelled", c.cancelled}, {"not_needed", c.not_needed}};
}

void ReadCounts(ObjectReader& tasks, Diagnostics& diag, std::string_view kind, TaskCounts* c) {
  const json* j = tasks.Object(kind, false);
  if (j == nullptr) {
    return;
  }
  ObjectReader r(*j, tasks.PointerOf(kind), diag);
  for (auto [state, out] :
       {std::pair{"queued", &c->queued}, std::pair{"leased", &c->leased},
        std::pair{"done", &c->done}, std::pair{"failed", &c->failed},
        std::pair{"cancelled", &c->cancelled}, std::pair{"not_needed", &c->not_needed}}) {
    NonNegative(r, diag, state, out, false);
  }
}

json SetupJson(const std::optional<BatchSetup>& setup) {
  if (!setup) {
    return nullptr;
  }
  return {{"server_profile", setup->server_profile},
          {"server_digest", setup->server_digest},
          {"programs", setup->programs}};
}

BatchSetup ReadSetup(const json& j, Diagnostics& diag) {
  ObjectReader r(j, "/setup", diag);
  BatchSetup s;
  r.String("server_profile", &s.server_profile, true);
  r.String("server_digest", &s.server_digest, true);
  if (const json* programs = r.Object("programs", true); programs != nullptr) {
    ObjectReader pr(*programs, "/setup/programs", diag);
    for (const auto& [team, digest] : programs->items()) {
      pr.String(team, &s.programs[team], true);
    }
  }
  return s;
}

}  // namespace

json BatchStatus::ToJson() const {
  return {{"id", id},
          {"name", name},
          {"label", OrNull(label)},
          {"created_at", created_at},
          {"finished_at", OrNull(finished_at)},
          {"cancelled_at", OrNull(cancelled_at)},
          {"state", state},
          {"tasks",
           {{"match", CountsJson(match_tasks)},
            {"extract", CountsJson(extract_tasks)},
            {"train", CountsJson(train_tasks)}}},
          {"matches",
           {{"total", matches.total},
            {"done", matches.done},
            {"failed", matches.failed},
            {"cancelled", matches.cancelled},
            {"not_needed", matches.not_needed},
            {"planned", matches.planned},
            {"waiting_for_training", matches.waiting_for_training},
            {"not_played", matches.not_played}}},
          {"matches_per_hour", OrNull(matches_per_hour)},
          {"eta_seconds", OrNull(eta_seconds)},
          {"sequential", sequential ? sequential->ToJson() : json(nullptr)},
          {"setup", SetupJson(setup)},
          {"spec", spec}};
}

Result<BatchStatus> BatchStatus::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  BatchStatus b;
  r.PositiveInt("id", &b.id, true);
  r.String("name", &b.name, true);
  NullableString(r, "label", &b.label, false);
  r.Int("created_at", &b.created_at, false);
  NullableInt(r, "finished_at", &b.finished_at, false);
  NullableInt(r, "cancelled_at", &b.cancelled_at, false);
  if (r.String("state", &b.state, true) && b.state != "running" && b.state != "finished" &&
      b.state != "cancelled") {
    diag.Add("/state", "must be running, finished or cancelled, not \"" + b.state + "\"");
  }
  if (const json* tasks = r.Object("tasks", true); tasks != nullptr) {
    ObjectReader tr(*tasks, "/tasks", diag);
    ReadCounts(tr, diag, "match", &b.match_tasks);
    ReadCounts(tr, diag, "extract", &b.extract_tasks);
    ReadCounts(tr, diag, "train", &b.train_tasks);
  }
  if (const json* m = r.Object("matches", true); m != nullptr) {
    ObjectReader mr(*m, "/matches", diag);
    NonNegative(mr, diag, "total", &b.matches.total, true);
    NonNegative(mr, diag, "done", &b.matches.done, true);
    NonNegative(mr, diag, "failed", &b.matches.failed, false);
    NonNegative(mr, diag, "cancelled", &b.matches.cancelled, false);
    NonNegative(mr, diag, "not_needed", &b.matches.not_needed, false);
    b.matches.planned = b.matches.total;
    NonNegative(mr, diag, "planned", &b.matches.planned, false);
    NonNegative(mr, diag, "waiting_for_training", &b.matches.waiting_for_training, false);
    NonNegative(mr, diag, "not_played", &b.matches.not_played, false);
  }
  NullableNumber(r, "matches_per_hour", &b.matches_per_hour, false);
  NullableNumber(r, "eta_seconds", &b.eta_seconds, false);
  if (const json* seq = r.Member("sequential", false); seq != nullptr && !seq->is_null()) {
    b.sequential = SequentialView::FromJson(*seq, "/sequential", diag);
  }
  if (const json* setup = r.Member("setup", false); setup != nullptr && !setup->is_null()) {
    b.setup = ReadSetup(*setup, diag);
  }
  ReadObject(r, "spec", &b.spec);
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return b;
}

json BatchChanged::ToJson(std::string_view key) const {
  return {{"id", id}, {std::string(key), tasks}};
}

Result<BatchChanged> BatchChanged::FromJson(const json& j, std::string_view key,
                                            std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  BatchChanged c;
  r.PositiveInt("id", &c.id, true);
  NonNegative(r, diag, key, &c.tasks, true);
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return c;
}

json BatchResults::RowJson(const MatchRow& m) {
  json row = {{"task", m.task}, {"index", m.index}, {"state", m.state}, {"attempts", m.attempts},
              {"left", m.left}, {"right", m.right}, {"seed", m.seed}};
  if (m.duration_ms) {
    row["duration_ms"] = *m.duration_ms;
  }
  if (m.finished_at_ms) {
    row["finished_at_ms"] = *m.finished_at_ms;
  }
  if (m.error) {
    row["error"] = *m.error;
  }
  if (m.outcome) {
    row["outcome"] = *m.outcome;
    row["left_score"] = OrNull(m.left_score);
    row["right_score"] = OrNull(m.right_score);
    row["left_penalty"] = OrNull(m.left_penalty);
    row["right_penalty"] = OrNull(m.right_penalty);
    row["validity"] = m.validity;
    row["timings"] = m.timings;
    if (m.port) {
      row["port"] = *m.port;
    }
    if (m.detail) {
      row["detail"] = *m.detail;
    }
    if (m.worker) {
      row["worker"] = *m.worker;
    }
    row["provenance"] = m.provenance;
  }
  json arts = json::array();
  for (const StoredArtifact& a : m.artifacts) {
    json art = {{"name", a.name}, {"size", a.size}, {"sha256", a.sha256}};
    if (!a.shared_path.empty()) {
      art["shared_path"] = a.shared_path;
    }
    arts.push_back(std::move(art));
  }
  row["artifacts"] = arts;
  return row;
}

json BatchResults::ToJson() const {
  json rows = json::array();
  rows.get_ref<json::array_t&>().reserve(matches.size());
  for (const MatchRow& m : matches) {
    rows.push_back(RowJson(m));
  }
  json out = {{"batch", batch}};
  out["matches"] = std::move(rows);  // not copied, as an initializer list would (10,000 rows)
  return out;
}

Result<BatchResults> BatchResults::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  BatchResults out;
  r.Int("batch", &out.batch, false);
  const json* rows = r.Member("matches", true);
  if (rows != nullptr && !rows->is_array()) {
    diag.Add("/matches", "must be an array");
    rows = nullptr;
  }
  for (size_t i = 0; rows != nullptr && i < rows->size(); ++i) {
    ObjectReader mr((*rows)[i], JsonPointerAppend("/matches", i), diag);
    MatchRow m;
    mr.PositiveInt("task", &m.task, true);
    NonNegative(mr, diag, "index", &m.index, true);
    mr.String("state", &m.state, true);
    NonNegative(mr, diag, "attempts", &m.attempts, false);
    mr.String("left", &m.left, true);
    mr.String("right", &m.right, true);
    mr.Int("seed", &m.seed, false);
    NullableInt(mr, "duration_ms", &m.duration_ms, false);
    NullableInt(mr, "finished_at_ms", &m.finished_at_ms, false);
    NullableString(mr, "error", &m.error, false);
    NullableString(mr, "outcome", &m.outcome, false);
    for (auto [a, b, va, vb] :
         {std::tuple{"left_score", "right_score", &m.left_score, &m.right_score},
          std::tuple{"left_penalty", "right_penalty", &m.left_penalty, &m.right_penalty}}) {
      NullableInt(mr, a, va, false);
      NullableInt(mr, b, vb, false);
      if (va->has_value() != vb->has_value()) {
        diag.Add(mr.pointer(), std::string("\"") + a + "\" and \"" + b + "\" come together");
      }
    }
    NullableInt(mr, "port", &m.port, false);
    NullableString(mr, "detail", &m.detail, false);
    NullableString(mr, "worker", &m.worker, false);
    ReadObject(mr, "validity", &m.validity);
    ReadObject(mr, "timings", &m.timings);
    ReadObject(mr, "provenance", &m.provenance);
    const json* arts = mr.Member("artifacts", false);
    if (arts != nullptr && !arts->is_array()) {
      diag.Add(mr.PointerOf("artifacts"), "must be an array");
      arts = nullptr;
    }
    for (size_t k = 0; arts != nullptr && k < arts->size(); ++k) {
      ObjectReader ar((*arts)[k], JsonPointerAppend(mr.PointerOf("artifacts"), k), diag);
      StoredArtifact a;
      ar.String("name", &a.name, true);
      NonNegative(ar, diag, "size", &a.size, false);
      ar.String("sha256", &a.sha256, false);
      ar.String("shared_path", &a.shared_path, false);
      m.artifacts.push_back(std::move(a));
    }
    out.matches.push_back(std::move(m));
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return out;
}

json DatasetList::ToJson() const {
  json sums = json::array();
  for (const DatasetSum& d : datasets) {
    sums.push_back({{"team", d.team},
                    {"level", std::string(Name(d.level))},
                    {"sampling", std::string(Name(d.sampling))},
                    {"samples", d.samples},
                    {"shards", d.shards},
                    {"batches", d.batches}});
  }
  json out = {{"datasets", sums}};
  if (shards) {
    json rows = json::array();
    for (const ShardListed& sh : *shards) {
      rows.push_back({{"task", sh.task},
                      {"batch", sh.batch},
                      {"team", sh.team},
                      {"level", std::string(Name(sh.level))},
                      {"sampling", std::string(Name(sh.sampling))},
                      {"samples", sh.samples},
                      {"artifact", sh.artifact}});
    }
    out["shards"] = rows;
  }
  return out;
}

namespace {

void ReadLevel(ObjectReader& r, Diagnostics& diag, FeatureLevel* out) {
  std::string name;
  if (r.String("level", &name, true)) {
    if (std::optional<FeatureLevel> l = ParseFeatureLevel(name)) {
      *out = *l;
    } else {
      diag.Add(r.PointerOf("level"), "must be low, mid or high, not \"" + name + "\"");
    }
  }
}

// An array member: each element's pointer to `each`; nullptr-safe.
template <class F>
void ForEach(ObjectReader& r, Diagnostics& diag, std::string_view key, bool required, F each) {
  const json* a = r.Member(key, required);
  if (a != nullptr && !a->is_array()) {
    diag.Add(r.PointerOf(key), "must be an array");
    return;
  }
  for (size_t i = 0; a != nullptr && i < a->size(); ++i) {
    each((*a)[i], JsonPointerAppend(r.PointerOf(key), i));
  }
}

// What Table 2 shows beside a model's accuracy, when the trainer wrote it:
// anything missing or malformed is left out (the metrics are free-form).
void ReadTrainerExtras(const json& metrics, ModelListed* m) {
  Diagnostics optional("metrics");
  ObjectReader xr(metrics, "", optional);
  if (double v = 0; xr.Number("samples_per_match", &v, false) && v >= 0) {
    m->samples_per_match = v;
  }
  const json* baselines = xr.Object("baselines", false);
  if (baselines == nullptr) {
    return;
  }
  ObjectReader br(*baselines, "", optional);
  for (const char* name : {"most_frequent", "nearest_teammate", "holder"}) {
    if (const json* b = br.Object(name, false); b != nullptr) {
      ObjectReader rr(*b, "", optional);
      double top1 = 0, top2 = 0;
      if (rr.Number("top1", &top1, true) && rr.Number("top2", &top2, true)) {
        m->baselines[name] = {top1, top2};
      }
    }
  }
}

}  // namespace

Result<DatasetList> DatasetList::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  DatasetList out;
  ForEach(r, diag, "datasets", true, [&](const json& e, const std::string& at) {
    ObjectReader dr(e, at, diag);
    DatasetSum d;
    dr.String("team", &d.team, true);
    ReadLevel(dr, diag, &d.level);
    ReadSamplingField(dr, diag, &d.sampling);
    NonNegative(dr, diag, "samples", &d.samples, true);
    NonNegative(dr, diag, "shards", &d.shards, true);
    ForEach(dr, diag, "batches", false, [&](const json& b, const std::string& bat) {
      if (b.is_number_integer()) {
        d.batches.push_back(b.get<int64_t>());
      } else {
        diag.Add(bat, "must be an integer");
      }
    });
    out.datasets.push_back(std::move(d));
  });
  if (r.Has("shards")) {
    out.shards.emplace();
    ForEach(r, diag, "shards", false, [&](const json& e, const std::string& at) {
      ObjectReader sr(e, at, diag);
      ShardListed sh;
      sr.PositiveInt("task", &sh.task, true);
      sr.PositiveInt("batch", &sh.batch, false);
      sr.String("team", &sh.team, true);
      ReadLevel(sr, diag, &sh.level);
      ReadSamplingField(sr, diag, &sh.sampling);
      NonNegative(sr, diag, "samples", &sh.samples, false);
      sr.String("artifact", &sh.artifact, true);
      out.shards->push_back(std::move(sh));
    });
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return out;
}

json ModelList::ToJson() const {
  json rows = json::array();
  for (const ModelListed& m : models) {
    rows.push_back({{"task", m.task},
                    {"batch", m.batch},
                    {"team", m.team},
                    {"level", std::string(Name(m.level))},
                    {"sampling", std::string(Name(m.sampling))},
                    {"samples", m.samples},
                    {"artifact", m.artifact},
                    {"created_at", m.created_at},
                    {"metrics", m.metrics}});
  }
  return {{"models", rows}};
}

Result<ModelList> ModelList::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  ModelList out;
  ForEach(r, diag, "models", true, [&](const json& e, const std::string& at) {
    ObjectReader mr(e, at, diag);
    ModelListed m;
    mr.PositiveInt("task", &m.task, true);
    mr.PositiveInt("batch", &m.batch, false);
    mr.String("team", &m.team, true);
    ReadLevel(mr, diag, &m.level);
    ReadSamplingField(mr, diag, &m.sampling);
    NonNegative(mr, diag, "samples", &m.samples, true);
    mr.String("artifact", &m.artifact, false);
    mr.Int("created_at", &m.created_at, false);
    if (const json* metrics = mr.Object("metrics", true); metrics != nullptr) {
      m.metrics = *metrics;
      ObjectReader xr(*metrics, mr.PointerOf("metrics"), diag);
      xr.Number("top1", &m.top1, true);
      xr.Number("top2", &m.top2, true);
      // The test set's size, when the trainer said it; anything else is left.
      Diagnostics optional("metrics");
      static const json kNone = json::object();
      const json* split = xr.Member("split", false);
      ObjectReader sr(split != nullptr ? *split : kNone, "", optional);
      if (const json* test = sr.Object("test", false); test != nullptr) {
        ObjectReader tr(*test, "", optional);
        int64_t n = 0;
        if (tr.Int("samples", &n, false) && n >= 0) {
          m.test_samples = n;
        }
      }
      ReadTrainerExtras(*metrics, &m);
    }
    out.models.push_back(std::move(m));
  });
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return out;
}

}  // namespace kickoff::msg
