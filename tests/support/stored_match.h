// A match whose game log is a given file (a real rcssserver log of
// ../shared/data), stored as a worker stores one: leased, game.rcg.gz
// uploaded, completed with the score the C++ reader finds in it. For the
// dashboard's tests and benchmark. No worker may be running against the
// coordinator (it would lease the task), and no other match may be queued
// (it would be leased instead).
#ifndef KICKOFF_TESTS_SUPPORT_STORED_MATCH_H_
#define KICKOFF_TESTS_SUPPORT_STORED_MATCH_H_

#include <cstdint>
#include <functional>
#include <string>

#include "client/coordinator_api.h"
#include "core/messages.h"
#include "core/status.h"

namespace kickoff::testing {

// Leases batch's next match and completes it with the log: its task id.
Result<int64_t> StoreLog(client::CoordinatorApi& api, int64_t batch, const std::string& rcg_gz);

// The batch of one match (minisim's teams) for StoreLog.
nlohmann::json OneMatchSpec();

// Leases match tasks one at a time, as a worker named "fixture" would, and
// completes each with what `complete` makes of it, until none is left or
// `most` are done: how many were completed.
Result<int> CompleteMatches(client::CoordinatorApi& api, int most,
                            const std::function<msg::Completion(const msg::LeasedTask&)>& complete);

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_STORED_MATCH_H_
