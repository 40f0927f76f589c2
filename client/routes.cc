#include "client/routes.h"

#include "client/api_client.h"

namespace kickoff::client::routes {
namespace {

// A target with its query: parameters added in order, each once.
class Query {
 public:
  explicit Query(std::string path) : target_(std::move(path)) {}
  Query& Add(std::string_view key, std::string_view value) {
    target_ += first_ ? '?' : '&';
    target_ += key;
    target_ += '=';
    target_ += UrlEncode(std::string(value));
    first_ = false;
    return *this;
  }
  Query& AddIf(std::string_view key, const std::optional<std::string>& value) {
    return value ? Add(key, *value) : *this;
  }
  std::string str() const { return target_; }

 private:
  std::string target_;
  bool first_ = true;
};

std::string Segment(std::string_view s) { return UrlEncode(std::string(s)); }

}  // namespace

std::string Health() { return "/v1/health"; }
std::string Metrics() { return "/metrics"; }
std::string UiCodes() { return "/v1/ui/codes"; }
std::string UiLogin(std::string_view code) { return "/ui/login?code=" + std::string(code); }
std::string Batches() { return "/v1/batches"; }

std::string BatchList(int64_t last, const std::optional<std::string>& label) {
  return Query("/v1/batches").Add("last", std::to_string(last)).AddIf("label", label).str();
}

std::string Batch(std::string_view id) { return "/v1/batches/" + Segment(id); }

std::string BatchAction(std::string_view id, std::string_view action) {
  return Batch(id) + "/" + std::string(action);
}

std::string BatchResults(std::string_view id) { return Batch(id) + "/results"; }

std::string Datasets(const DatasetQuery& q) {
  Query t("/v1/datasets");
  t.AddIf("team", q.team).AddIf("batch", q.batch);
  if (q.shards) {
    t.Add("shards", "1");
  }
  return t.str();
}

std::string Models(const ModelQuery& q) {
  Query t("/v1/models");
  if (!q.batches.empty()) {
    std::string list;
    for (const std::string& b : q.batches) {
      list += (list.empty() ? "" : ",") + b;
    }
    t.Add("batch", list);
  }
  t.AddIf("team", q.team);
  if (q.curves) {
    t.Add("curves", "1");
  }
  return t.str();
}

std::string Lease() { return "/v1/lease"; }

std::string Heartbeat() { return "/v1/heartbeat"; }

std::string TaskAction(int64_t task, std::string_view action) {
  return "/v1/tasks/" + std::to_string(task) + "/" + std::string(action);
}

std::string UploadState(int64_t task, std::string_view name, std::string_view attempt_id) {
  return Query(TaskAction(task, "uploads") + "/" + Segment(name))
      .Add("attempt_id", attempt_id)
      .str();
}

std::string Artifact(int64_t task, std::string_view name) {
  return TaskAction(task, "artifacts") + "/" + Segment(name);
}

std::string ArtifactInfo(int64_t task, std::string_view name) {
  return Query(Artifact(task, name)).Add("info", "1").str();
}

std::string ArtifactUpload(const ArtifactPut& put) {
  Query t(Artifact(put.task, put.name));
  t.Add("attempt_id", put.attempt_id);
  if (put.size) {
    t.Add("size", std::to_string(*put.size));
  }
  t.AddIf("sha256", put.sha256);
  if (put.offset > 0 || put.partial) {
    t.Add("offset", std::to_string(put.offset));
  }
  if (put.partial) {
    t.Add("partial", "1");
  }
  return t.str();
}

}  // namespace kickoff::client::routes
