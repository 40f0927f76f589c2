// StoreLoggedMatch: a match of a new batch on the Cluster's kickoffd whose
// game log is a given file (a real rcssserver log of ../shared/data), stored
// as a worker stores one: leased, game.rcg.gz uploaded, completed with the
// score the C++ reader finds in it. For the dashboard's tests and benchmark.
// No worker may be running against the Cluster (it would lease the task),
// and no other match may be queued (it would be leased instead).
#ifndef KICKOFF_TESTS_SUPPORT_STORED_MATCH_H_
#define KICKOFF_TESTS_SUPPORT_STORED_MATCH_H_

#include <cstdint>
#include <string>

#include "core/status.h"
#include "tests/support/cluster.h"

namespace kickoff::testing {

struct StoredMatch {
  int64_t batch = 0;
  int64_t task = 0;
};

Result<StoredMatch> StoreLoggedMatch(Cluster& cluster, const std::string& rcg_gz);

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_STORED_MATCH_H_
