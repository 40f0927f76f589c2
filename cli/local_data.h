// LocalData: a data directory read in place, for `kickoff results|status|
// batches|datasets|report --data DIR` without a running kickoffd: the
// directory's coordinator opened read-only (orchestrator::Coordinator::
// OpenReadOnly: nothing is created, migrated or swept) and served by the same
// HTTP API on a private loopback port of this process, with a token of its
// own, so that every command reads it exactly as it reads a kickoffd.
#ifndef KICKOFF_CLI_LOCAL_DATA_H_
#define KICKOFF_CLI_LOCAL_DATA_H_

#include <memory>
#include <string>

#include "client/api_client.h"
#include "core/status.h"

namespace kickoff::cli {

class LocalData {
 public:
  // NotFound when dir holds no kickoff.db; FailedPrecondition when its schema
  // is older or newer than this kickoff's.
  static Result<std::unique_ptr<LocalData>> Open(const std::string& dir);
  ~LocalData();
  LocalData(const LocalData&) = delete;
  LocalData& operator=(const LocalData&) = delete;

  const client::Endpoint& endpoint() const { return endpoint_; }

 private:
  struct Impl;
  LocalData() = default;
  std::unique_ptr<Impl> impl_;
  client::Endpoint endpoint_;
};

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_LOCAL_DATA_H_
