// A stored task's payload (planned by follow_ups.h), read as strictly as any
// JSON: a payload that does not read is an internal error. For the
// coordinator's files only.
#ifndef KICKOFF_ORCHESTRATOR_STORED_PAYLOAD_H_
#define KICKOFF_ORCHESTRATOR_STORED_PAYLOAD_H_

#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"
#include "db/store.h"

namespace kickoff::orchestrator {

template <typename Payload>
Result<Payload> StoredPayload(const db::TaskRow& task) {
  const nlohmann::json j = nlohmann::json::parse(task.payload, nullptr, false);
  Result<Payload> p = Payload::FromJson(j, "stored payload of task " + std::to_string(task.id));
  if (!p.ok()) {
    return Status::Internal(p.status().message());
  }
  return p;
}

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_STORED_PAYLOAD_H_
