#include "core/messages.h"

#include <algorithm>
#include <set>
#include <tuple>

namespace kickoff::msg {
namespace {

using nlohmann::json;

// A free-form object member: copied when present (and an object).
void ReadObject(ObjectReader& r, std::string_view key, json* out) {
  if (const json* j = r.Object(key, false); j != nullptr) {
    *out = *j;
  }
}

// Two optional non-negative integers that come as a pair.
void ReadPair(ObjectReader& r, Diagnostics& diag, const char* a, const char* b,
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

void NonNegative(ObjectReader& r, Diagnostics& diag, std::string_view key, int64_t* out,
                 bool required) {
  if (r.Int(key, out, required) && *out < 0) {
    diag.Add(r.PointerOf(key), "must not be negative");
  }
}

// A member that may be null: nullopt then (and when absent).
void NullableInt(ObjectReader& r, std::string_view key, std::optional<int64_t>* out,
                 bool required) {
  const json* j = r.Member(key, required);
  int64_t v = 0;
  if (j != nullptr && !j->is_null() && r.Int(key, &v, true)) {
    *out = v;
  }
}

void NullableString(ObjectReader& r, std::string_view key, std::optional<std::string>* out,
                    bool required) {
  const json* j = r.Member(key, required);
  std::string v;
  if (j != nullptr && !j->is_null() && r.String(key, &v, true)) {
    *out = std::move(v);
  }
}

void NullableNumber(ObjectReader& r, std::string_view key, std::optional<double>* out,
                    bool required) {
  const json* j = r.Member(key, required);
  double v = 0;
  if (j != nullptr && !j->is_null() && r.Number(key, &v, true)) {
    *out = v;
  }
}

template <class T>
json OrNull(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace

json LeaseRequest::ToJson() const {
  json k = json::array();
  for (TaskKind kind : kinds) {
    k.push_back(std::string(Name(kind)));
  }
  return json{{"worker", worker}, {"kinds", k}, {"slots", slots}};
}

Result<LeaseRequest> LeaseRequest::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  LeaseRequest req;
  if (r.String("worker", &req.worker, true) && req.worker.empty()) {
    diag.Add("/worker", "must not be empty");
  }
  std::vector<std::string> kinds;
  if (r.StringArray("kinds", &kinds, true)) {
    for (size_t i = 0; i < kinds.size(); ++i) {
      auto k = ParseTaskKind(kinds[i]);
      if (!k) {
        diag.Add(JsonPointerAppend("/kinds", i), "unknown task kind \"" + kinds[i] + "\"");
      } else if (std::find(req.kinds.begin(), req.kinds.end(), *k) == req.kinds.end()) {
        req.kinds.push_back(*k);  // a kind named twice is asked for once
      }
    }
  }
  if (r.Int("slots", &req.slots, true) && (req.slots < 0 || req.slots > 256)) {
    diag.Add("/slots", "must be from 0 to 256");
  }
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return req;
}

json LeasedTask::ToJson() const {
  return json{{"id", id},
              {"batch", batch},
              {"kind", std::string(Name(kind))},
              {"attempt", attempt},
              {"attempt_id", attempt_id},
              {"lease_expires_at", lease_expires_at},
              {"payload", payload}};
}

json LeaseReply::ToJson() const {
  json t = json::array();
  for (const LeasedTask& task : tasks) {
    t.push_back(task.ToJson());
  }
  return json{{"tasks", t}, {"lease_ms", lease_ms}};
}

Result<LeaseReply> LeaseReply::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  LeaseReply reply;
  if (r.PositiveInt("lease_ms", &reply.lease_ms, true) && reply.lease_ms > 24 * 3600 * 1000) {
    diag.Add("/lease_ms", "must be at most a day");
  }
  const json* tasks = r.Member("tasks", true);
  r.Finish();
  if (tasks != nullptr && !tasks->is_array()) {
    diag.Add("/tasks", "must be an array");
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  std::set<int64_t> ids;
  std::set<std::string> attempts;
  for (size_t i = 0; i < tasks->size(); ++i) {
    const std::string at = JsonPointerAppend("/tasks", i);
    Diagnostics td{std::string(source)};
    ObjectReader tr((*tasks)[i], at, td);
    LeasedTask t;
    std::string kind;
    const bool have_id = tr.PositiveInt("id", &t.id, true);
    const bool have_attempt = tr.String("attempt_id", &t.attempt_id, true) && !t.attempt_id.empty();
    tr.PositiveInt("batch", &t.batch, true);
    if (tr.String("kind", &kind, true) && !ParseTaskKind(kind)) {
      td.Add(tr.PointerOf("kind"), "unknown task kind \"" + kind + "\"");
    }
    tr.PositiveInt("attempt", &t.attempt, true);
    tr.Int("lease_expires_at", &t.lease_expires_at, true);
    const json* payload = tr.Object("payload", true);
    tr.Finish();
    if (have_attempt && t.attempt_id.size() > 256) {
      td.Add(tr.PointerOf("attempt_id"), "longer than 256 bytes");
    }
    const bool repeated =
        (have_id && ids.count(t.id) != 0) || (have_attempt && attempts.count(t.attempt_id) != 0);
    if (repeated) {
      td.Add(at, "repeats the id or attempt_id of an earlier task of this reply");
    }
    if (!td.empty()) {
      RefusedTask bad;
      if (have_id) {
        bad.id = t.id;
      }
      if (have_attempt) {
        bad.attempt_id = t.attempt_id;
      }
      bad.reportable = have_id && have_attempt && !repeated && t.attempt_id.size() <= 256;
      bad.reason = td.ToStatus().message();
      reply.refused.push_back(std::move(bad));
    } else {
      t.kind = *ParseTaskKind(kind);
      t.payload = *payload;
      reply.tasks.push_back(std::move(t));
    }
    if (have_id) {
      ids.insert(t.id);
    }
    if (have_attempt) {
      attempts.insert(t.attempt_id);
    }
  }
  return reply;
}

json AttemptRef::ToJson() const { return json{{"attempt_id", attempt_id}}; }

Result<AttemptRef> AttemptRef::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  AttemptRef a;
  r.String("attempt_id", &a.attempt_id, true);
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return a;
}

json HeartbeatReply::ToJson() const { return json{{"ok", true}, {"lease_ms", lease_ms}}; }

Result<HeartbeatReply> HeartbeatReply::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  HeartbeatReply h;
  bool ok = false;
  r.Bool("ok", &ok, true);
  r.PositiveInt("lease_ms", &h.lease_ms, true);
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return h;
}

json Completion::ToJson() const {
  json j = {{"attempt_id", attempt_id}, {"success", success}};
  if (!error.empty()) {
    j["error"] = error;
  }
  if (!artifacts.empty()) {
    j["artifacts"] = artifacts;
  }
  if (result) {
    j["result"] = *result;
  }
  return j;
}

Result<Completion> Completion::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  Completion c;
  r.String("attempt_id", &c.attempt_id, true);
  r.Bool("success", &c.success, true);
  r.String("error", &c.error, false);
  r.StringArray("artifacts", &c.artifacts, false);
  if (const json* result = r.Object("result", false); result != nullptr) {
    c.result = *result;
  }
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return c;
}

json MatchResult::ToJson() const {
  json j = {{"outcome", std::string(Name(outcome))},
            {"validity", validity},
            {"timings", timings},
            {"provenance", provenance},
            {"exit_status", exit_status}};
  if (left_score && right_score) {
    j["left_score"] = *left_score;
    j["right_score"] = *right_score;
  }
  if (left_penalty && right_penalty) {
    j["left_penalty"] = *left_penalty;
    j["right_penalty"] = *right_penalty;
  }
  return j;
}

std::optional<MatchResult> MatchResult::FromJson(const json& j, const std::string& pointer,
                                                 Diagnostics& diag) {
  const size_t errors = diag.errors().size();
  ObjectReader r(j, pointer, diag);
  MatchResult m;
  std::string outcome;
  if (r.String("outcome", &outcome, true)) {
    if (auto o = ParseMatchOutcome(outcome); o) {
      m.outcome = *o;
    } else {
      diag.Add(r.PointerOf("outcome"), "unknown outcome \"" + outcome + "\"");
    }
  }
  ReadPair(r, diag, "left_score", "right_score", &m.left_score, &m.right_score);
  ReadPair(r, diag, "left_penalty", "right_penalty", &m.left_penalty, &m.right_penalty);
  ReadObject(r, "validity", &m.validity);
  ReadObject(r, "timings", &m.timings);
  ReadObject(r, "provenance", &m.provenance);
  ReadObject(r, "exit_status", &m.exit_status);
  r.Finish();
  if (diag.errors().size() != errors) {
    return std::nullopt;
  }
  return m;
}

json ExtractResult::ToJson() const {
  json s = json::array();
  for (const ShardResult& sh : shards) {
    s.push_back({{"team", sh.team},
                 {"level", std::string(Name(sh.level))},
                 {"artifact", sh.artifact},
                 {"samples", sh.samples}});
  }
  return json{{"shards", s}, {"log", log}, {"stats", stats}};
}

std::optional<ExtractResult> ExtractResult::FromJson(const json& j, const std::string& pointer,
                                                     Diagnostics& diag) {
  const size_t errors = diag.errors().size();
  ObjectReader r(j, pointer, diag);
  ExtractResult e;
  const json* shards = r.Member("shards", true);
  ReadObject(r, "log", &e.log);
  ReadObject(r, "stats", &e.stats);
  r.Finish();
  const std::string at = r.PointerOf("shards");
  if (shards != nullptr && !shards->is_array()) {
    diag.Add(at, "must be an array");
  } else if (shards != nullptr) {
    for (size_t i = 0; i < shards->size(); ++i) {
      ObjectReader sr((*shards)[i], JsonPointerAppend(at, i), diag);
      ShardResult sh;
      std::string level;
      sr.String("team", &sh.team, true);
      if (sr.String("level", &level, true)) {
        if (auto l = ParseFeatureLevel(level); l) {
          sh.level = *l;
        } else {
          diag.Add(sr.PointerOf("level"), "unknown level \"" + level + "\"");
        }
      }
      sr.String("artifact", &sh.artifact, true);
      NonNegative(sr, diag, "samples", &sh.samples, true);
      sr.Finish();
      e.shards.push_back(std::move(sh));
    }
  }
  if (diag.errors().size() != errors) {
    return std::nullopt;
  }
  return e;
}

json TrainResult::ToJson() const {
  json m = metrics;
  m["top1"] = top1;
  m["top2"] = top2;
  return json{{"model", {{"artifact", artifact}, {"samples", samples}, {"metrics", m}}}};
}

std::optional<TrainResult> TrainResult::FromJson(const json& j, const std::string& pointer,
                                                 Diagnostics& diag) {
  const size_t errors = diag.errors().size();
  ObjectReader r(j, pointer, diag);
  const json* model = r.Member("model", true);
  r.Finish();
  TrainResult t;
  if (model != nullptr) {
    ObjectReader mr(*model, r.PointerOf("model"), diag);
    mr.String("artifact", &t.artifact, true);
    NonNegative(mr, diag, "samples", &t.samples, true);
    const json* metrics = mr.Object("metrics", true);
    mr.Finish();
    if (metrics != nullptr) {
      // The rest of the metrics is the trainer's report, kept as it is.
      ObjectReader xr(*metrics, mr.PointerOf("metrics"), diag);
      xr.Number("top1", &t.top1, true);
      xr.Number("top2", &t.top2, true);
      t.metrics = *metrics;
    }
  }
  if (diag.errors().size() != errors) {
    return std::nullopt;
  }
  return t;
}

json UploadState::ToJson() const {
  json j = {{"name", name}, {"received", received}, {"complete", complete}};
  if (complete) {
    j["size"] = received;
    j["sha256"] = sha256;
  }
  return j;
}

Result<UploadState> UploadState::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  UploadState u;
  int64_t size = 0;
  r.String("name", &u.name, true);
  NonNegative(r, diag, "received", &u.received, true);
  r.Bool("complete", &u.complete, true);
  r.Int("size", &size, u.complete);
  r.String("sha256", &u.sha256, u.complete);
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return u;
}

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
                    {"matches_failed", b.matches_failed}});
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
      list.batches.push_back(std::move(b));
    }
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return list;
}

namespace {

json CountsJson(const TaskCounts& c) {
  return {{"queued", c.queued},
          {"leased", c.leased},
          {"done", c.done},
          {"failed", c.failed},
          {"cancelled", c.cancelled}};
}

void ReadCounts(ObjectReader& tasks, Diagnostics& diag, std::string_view kind, TaskCounts* c) {
  const json* j = tasks.Object(kind, false);
  if (j == nullptr) {
    return;
  }
  ObjectReader r(*j, tasks.PointerOf(kind), diag);
  for (auto [state, out] : {std::pair{"queued", &c->queued}, std::pair{"leased", &c->leased},
                            std::pair{"done", &c->done}, std::pair{"failed", &c->failed},
                            std::pair{"cancelled", &c->cancelled}}) {
    NonNegative(r, diag, state, out, false);
  }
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
            {"planned", matches.planned},
            {"waiting_for_training", matches.waiting_for_training},
            {"not_played", matches.not_played}}},
          {"matches_per_hour", OrNull(matches_per_hour)},
          {"eta_seconds", OrNull(eta_seconds)},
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
    b.matches.planned = b.matches.total;
    NonNegative(mr, diag, "planned", &b.matches.planned, false);
    NonNegative(mr, diag, "waiting_for_training", &b.matches.waiting_for_training, false);
    NonNegative(mr, diag, "not_played", &b.matches.not_played, false);
  }
  NullableNumber(r, "matches_per_hour", &b.matches_per_hour, false);
  NullableNumber(r, "eta_seconds", &b.eta_seconds, false);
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
  json row = {{"task", m.task},       {"index", m.index}, {"state", m.state},
              {"attempts", m.attempts}, {"left", m.left},   {"right", m.right},
              {"seed", m.seed}};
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
    arts.push_back({{"name", a.name}, {"size", a.size}, {"sha256", a.sha256}});
  }
  row["artifacts"] = arts;
  return row;
}

json BatchResults::ToJson() const {
  json rows = json::array();
  for (const MatchRow& m : matches) {
    rows.push_back(RowJson(m));
  }
  return {{"batch", batch}, {"matches", rows}};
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
    for (auto [a, b, va, vb] : {std::tuple{"left_score", "right_score", &m.left_score, &m.right_score},
                                std::tuple{"left_penalty", "right_penalty", &m.left_penalty,
                                           &m.right_penalty}}) {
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
    }
    out.models.push_back(std::move(m));
  });
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return out;
}

json PartReceived::ToJson() const { return {{"received", received}}; }

Result<PartReceived> PartReceived::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  PartReceived p;
  NonNegative(r, diag, "received", &p.received, true);
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return p;
}

}  // namespace kickoff::msg
