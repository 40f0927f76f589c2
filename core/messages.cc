#include "core/messages.h"

#include <algorithm>
#include <set>
#include <tuple>

#include "core/message_fields.h"

namespace kickoff::msg {

using nlohmann::json;
using namespace fields;  // NOLINT: the shared field readers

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
  return json{
      {"id", id},           {"batch", batch},           {"kind", std::string(Name(kind))},
      {"attempt", attempt}, {"attempt_id", attempt_id}, {"lease_expires_at", lease_expires_at},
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
    // Recorded before `t` is moved into the reply: a moved-from attempt_id
    // is empty, and a later task repeating it would go unnoticed.
    if (have_id) {
      ids.insert(t.id);
    }
    if (have_attempt) {
      attempts.insert(t.attempt_id);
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

json WorkerHeartbeat::ToJson() const {
  json l = json::array();
  for (const LeaseRef& lease : leases) {
    l.push_back({{"task", lease.task}, {"attempt_id", lease.attempt_id}});
  }
  return json{{"worker", worker}, {"leases", l}};
}

namespace {

// The array member `key` (required): nullptr, with the problem in diag, when
// it is missing, not an array or longer than max.
const json* ArrayMember(ObjectReader& r, Diagnostics& diag, std::string_view key, size_t max) {
  const json* a = r.Member(key, true);
  if (a == nullptr) {
    return nullptr;
  }
  if (!a->is_array()) {
    diag.Add(r.PointerOf(key), "must be an array");
    return nullptr;
  }
  if (a->size() > max) {
    diag.Add(r.PointerOf(key), "must have at most " + std::to_string(max) + " elements, not " +
                                   std::to_string(a->size()));
    return nullptr;
  }
  return a;
}

}  // namespace

Result<WorkerHeartbeat> WorkerHeartbeat::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  WorkerHeartbeat h;
  if (r.String("worker", &h.worker, true) && h.worker.empty()) {
    diag.Add("/worker", "must not be empty");
  }
  const json* leases = ArrayMember(r, diag, "leases", kMaxLeases);
  r.Finish();
  std::set<int64_t> tasks;
  for (size_t i = 0; leases != nullptr && i < leases->size(); ++i) {
    const std::string at = JsonPointerAppend("/leases", i);
    ObjectReader lr((*leases)[i], at, diag);
    LeaseRef lease;
    const bool have_task = lr.PositiveInt("task", &lease.task, true);
    if (lr.String("attempt_id", &lease.attempt_id, true) &&
        (lease.attempt_id.empty() || lease.attempt_id.size() > 256)) {
      diag.Add(lr.PointerOf("attempt_id"), "must be 1 to 256 bytes");
    }
    lr.Finish();
    if (have_task && !tasks.insert(lease.task).second) {
      diag.Add(lr.PointerOf("task"), "task " + std::to_string(lease.task) + " is listed twice");
    }
    h.leases.push_back(std::move(lease));
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return h;
}

StatusCode LeaseRefusal::code() const {
  if (error == "gone") {
    return StatusCode::kCancelled;
  }
  if (error == "conflict") {
    return StatusCode::kFailedPrecondition;
  }
  return StatusCode::kNotFound;
}

std::optional<std::string> LeaseRefusal::ErrorOf(StatusCode code) {
  switch (code) {
    case StatusCode::kCancelled:
      return "gone";
    case StatusCode::kFailedPrecondition:
      return "conflict";
    case StatusCode::kNotFound:
      return "not_found";
    default:
      return std::nullopt;
  }
}

json WorkerHeartbeatReply::ToJson() const {
  json r = json::array();
  for (const LeaseRefusal& no : refused) {
    r.push_back({{"task", no.task}, {"error", no.error}, {"detail", no.detail}});
  }
  return json{{"lease_ms", lease_ms}, {"renewed", renewed}, {"refused", r}};
}

Result<WorkerHeartbeatReply> WorkerHeartbeatReply::FromJson(const json& j,
                                                            std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  WorkerHeartbeatReply reply;
  if (r.PositiveInt("lease_ms", &reply.lease_ms, true) && reply.lease_ms > 24 * 3600 * 1000) {
    diag.Add("/lease_ms", "must be at most a day");
  }
  const json* renewed = ArrayMember(r, diag, "renewed", WorkerHeartbeat::kMaxLeases);
  const json* refused = ArrayMember(r, diag, "refused", WorkerHeartbeat::kMaxLeases);
  r.Finish();
  for (size_t i = 0; renewed != nullptr && i < renewed->size(); ++i) {
    const json& id = (*renewed)[i];
    if (!id.is_number_integer() || id.get<int64_t>() < 1) {
      diag.Add(JsonPointerAppend("/renewed", i), "must be a positive integer");
    } else {
      reply.renewed.push_back(id.get<int64_t>());
    }
  }
  for (size_t i = 0; refused != nullptr && i < refused->size(); ++i) {
    ObjectReader nr((*refused)[i], JsonPointerAppend("/refused", i), diag);
    LeaseRefusal no;
    nr.PositiveInt("task", &no.task, true);
    if (nr.String("error", &no.error, true) && no.error != "gone" && no.error != "conflict" &&
        no.error != "not_found") {
      diag.Add(nr.PointerOf("error"),
               "must be gone, conflict or not_found, not \"" + no.error + "\"");
    }
    nr.String("detail", &no.detail, false);
    nr.Finish();
    reply.refused.push_back(std::move(no));
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return reply;
}

json Completion::ToJson() const {
  json j = {{"attempt_id", attempt_id}, {"success", success}};
  if (!error.empty()) {
    j["error"] = error;
  }
  if (!artifacts.empty()) {
    j["artifacts"] = artifacts;
  }
  if (!shared_artifacts.empty()) {
    json& shared = j["shared_artifacts"] = json::array();
    for (const SharedArtifact& a : shared_artifacts) {
      shared.push_back(a.ToJson());
    }
  }
  if (result) {
    j["result"] = *result;
  }
  return j;
}

json SharedArtifact::ToJson() const {
  return {{"name", name}, {"path", path}, {"size", size}, {"sha256", sha256}};
}

namespace {

bool IsSha256Hex(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// "shared_artifacts" of a completion: names unique among them and the
// uploaded ones (`names`, which gets theirs).
void ReadSharedArtifacts(const json& list, Diagnostics& diag, std::set<std::string>& names,
                         std::vector<SharedArtifact>* out) {
  if (!list.is_array() || list.size() > Completion::kMaxSharedArtifacts) {
    diag.Add("/shared_artifacts", "must be an array of at most " +
                                      std::to_string(Completion::kMaxSharedArtifacts) +
                                      " artifacts");
    return;
  }
  for (size_t i = 0; i < list.size(); ++i) {
    ObjectReader r(list[i], JsonPointerAppend("/shared_artifacts", i), diag);
    SharedArtifact a;
    if (r.String("name", &a.name, true) && !names.insert(a.name).second) {
      diag.Add(r.PointerOf("name"), "\"" + a.name + "\" is named twice in this completion");
    }
    if (r.String("path", &a.path, true) && (a.path.empty() || a.path.size() > 1024)) {
      diag.Add(r.PointerOf("path"), "must be 1 to 1024 bytes");
    }
    NonNegative(r, diag, "size", &a.size, true);
    if (r.String("sha256", &a.sha256, true) && !IsSha256Hex(a.sha256)) {
      diag.Add(r.PointerOf("sha256"), "must be 64 lowercase hex digits");
    }
    r.Finish();
    out->push_back(std::move(a));
  }
}

}  // namespace

Result<Completion> Completion::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  Completion c;
  r.String("attempt_id", &c.attempt_id, true);
  r.Bool("success", &c.success, true);
  r.String("error", &c.error, false);
  r.StringArray("artifacts", &c.artifacts, false);
  const json* shared = r.Member("shared_artifacts", false);
  if (const json* result = r.Object("result", false); result != nullptr) {
    c.result = *result;
  }
  r.Finish();
  if (shared != nullptr) {
    std::set<std::string> names(c.artifacts.begin(), c.artifacts.end());
    ReadSharedArtifacts(*shared, diag, names, &c.shared_artifacts);
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return c;
}

Result<Health> Health::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  Health h;
  r.Bool("ok", &h.ok, true);
  r.String("artifact_root", &h.artifact_root, false);
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return h;
}

json ArtifactInfo::ToJson() const {
  json j = {{"name", name},
            {"size", size},
            {"sha256", sha256},
            {"location", location},
            {"verified", verified}};
  if (!path.empty()) {
    j["path"] = path;
  }
  return j;
}

Result<ArtifactInfo> ArtifactInfo::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  ArtifactInfo a;
  r.String("name", &a.name, true);
  NonNegative(r, diag, "size", &a.size, true);
  if (r.String("sha256", &a.sha256, true) && !IsSha256Hex(a.sha256)) {
    diag.Add("/sha256", "must be 64 lowercase hex digits");
  }
  if (r.String("location", &a.location, true) && a.location != "data" && a.location != "shared") {
    diag.Add("/location", "must be \"data\" or \"shared\"");
  }
  if (r.String("path", &a.path, a.location == "shared") && a.location == "shared" &&
      a.path.empty()) {
    diag.Add("/path", "must not be empty");
  }
  r.String("verified", &a.verified, true);
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return a;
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
                 {"sampling", std::string(Name(sh.sampling))},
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
      ReadSamplingField(sr, diag, &sh.sampling);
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

json UiCode::ToJson() const { return {{"code", code}, {"expires_in_seconds", expires_in_seconds}}; }

Result<UiCode> UiCode::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  UiCode c;
  r.String("code", &c.code, true);
  NonNegative(r, diag, "expires_in_seconds", &c.expires_in_seconds, true);
  r.Finish();
  if (diag.empty() &&
      (c.code.size() != 32 || c.code.find_first_not_of("0123456789abcdef") != std::string::npos)) {
    diag.Add("/code", "must be 32 lowercase hex digits");
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return c;
}

}  // namespace kickoff::msg
