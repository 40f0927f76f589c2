// What a worker reads from a coordinator, a coordinator from a worker, and
// the CLI from a coordinator: each input is parsed with the strict reader and
// read as every message type of core/messages.h, and the tasks of a lease reply as the worker
// reads them (core/task_payloads.h, then MatchJobOf and TrainJobOf). Any input must give a value or
// a Status, never a crash, an exception or undefined behaviour.
#include <cstdint>
#include <string_view>

#include "core/messages.h"
#include "core/strict_json.h"
#include "core/task_payloads.h"
#include "worker/worker_loop.h"

namespace {

using namespace kickoff;

// A payload as the worker reads it, and written back as the coordinator
// writes it: what reads must write and read again the same.
void ReadMatch(const nlohmann::json& j) {
  if (auto p = msg::MatchPayload::FromJson(j, "payload"); p.ok()) {
    (void)worker::MatchJobOf(*p, "/nonexistent/run");
    if (!msg::MatchPayload::FromJson(p->ToJson(), "again").ok()) {
      __builtin_trap();
    }
  }
}
void ReadExtract(const nlohmann::json& j) {
  if (auto p = msg::ExtractPayload::FromJson(j, "payload"); p.ok()) {
    if (!msg::ExtractPayload::FromJson(p->ToJson(), "again").ok()) {
      __builtin_trap();
    }
  }
}
void ReadTrain(const nlohmann::json& j) {
  if (auto p = msg::TrainPayload::FromJson(j, "payload"); p.ok()) {
    (void)worker::TrainJobOf(*p);
    if (!msg::TrainPayload::FromJson(p->ToJson(), "again").ok()) {
      __builtin_trap();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace kickoff;
  auto j = ParseStrictJson(std::string_view(reinterpret_cast<const char*>(data), size), "input");
  if (!j.ok()) {
    return 0;
  }
  if (auto reply = msg::LeaseReply::FromJson(*j, "lease reply"); reply.ok()) {
    for (const msg::LeasedTask& t : reply->tasks) {
      switch (t.kind) {
        case TaskKind::kMatch:
          ReadMatch(t.payload);
          break;
        case TaskKind::kExtract:
          ReadExtract(t.payload);
          break;
        case TaskKind::kTrain:
          ReadTrain(t.payload);
          break;
      }
    }
    (void)reply->ToJson().dump();
  }
  // A payload on its own, as any kind.
  ReadMatch(*j);
  ReadExtract(*j);
  ReadTrain(*j);
  (void)msg::LeaseRequest::FromJson(*j, "body");
  (void)msg::AttemptRef::FromJson(*j, "body");
  (void)msg::HeartbeatReply::FromJson(*j, "heartbeat reply");
  // What is read back is written again as it was read.
  if (auto b = msg::WorkerHeartbeat::FromJson(*j, "body"); b.ok()) {
    if (!msg::WorkerHeartbeat::FromJson(b->ToJson(), "again").ok()) {
      __builtin_trap();
    }
  }
  if (auto r = msg::WorkerHeartbeatReply::FromJson(*j, "heartbeat reply"); r.ok()) {
    if (!msg::WorkerHeartbeatReply::FromJson(r->ToJson(), "again").ok()) {
      __builtin_trap();
    }
  }
  (void)msg::UploadState::FromJson(*j, "upload state");
  if (auto c = msg::Completion::FromJson(*j, "body");
      c.ok() && !msg::Completion::FromJson(c->ToJson(), "again").ok()) {
    __builtin_trap();  // a completion read (shared artifacts too) must read again
  }
  if (auto i = msg::ArtifactInfo::FromJson(*j, "artifact info"); i.ok()) {
    if (!msg::ArtifactInfo::FromJson(i->ToJson(), "again").ok()) {
      __builtin_trap();
    }
  }
  (void)msg::Health::FromJson(*j, "health");
  if (auto c = msg::Completion::FromJson(*j, "body"); c.ok() && c->result) {
    Diagnostics diag("body");
    (void)msg::MatchResult::FromJson(*c->result, "/result", diag);
    (void)msg::ExtractResult::FromJson(*c->result, "/result", diag);
    (void)msg::TrainResult::FromJson(*c->result, "/result", diag);
  }
  // What the CLI reads from kickoffd; each view read back is written again.
  (void)msg::PartReceived::FromJson(*j, "part reply");
  if (auto v = msg::Submitted::FromJson(*j, "reply"); v.ok()) {
    (void)v->ToJson().dump();
  }
  if (auto v = msg::BatchList::FromJson(*j, "batch list"); v.ok()) {
    (void)v->ToJson().dump();
  }
  if (auto v = msg::BatchStatus::FromJson(*j, "status"); v.ok()) {
    (void)v->ToJson().dump();
  }
  (void)msg::BatchChanged::FromJson(*j, "cancelled_tasks", "reply");
  if (auto v = msg::BatchResults::FromJson(*j, "results"); v.ok()) {
    (void)v->ToJson().dump();
  }
  if (auto v = msg::DatasetList::FromJson(*j, "datasets"); v.ok()) {
    (void)v->ToJson().dump();
  }
  if (auto v = msg::ModelList::FromJson(*j, "models"); v.ok()) {
    (void)v->ToJson().dump();
  }
  return 0;
}
