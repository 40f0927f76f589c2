#include "tests/support/stored_match.h"

#include "analysis/match_summary.h"
#include "core/messages.h"
#include "core/sha256.h"

namespace kickoff::testing {

nlohmann::json OneMatchSpec() {
  return {{"name", "stored-log"},
          {"server", {{"profile", "minisim"}}},
          {"seed", 1},
          {"matchups", nlohmann::json::array(
                           {{{"left", "Cyrus2017"}, {"right", "Helios2017"}, {"rounds", 1}}})}};
}

Result<int64_t> StoreLog(client::CoordinatorApi& api, int64_t batch, const std::string& rcg_gz) {
  KICKOFF_ASSIGN_OR_RETURN(analysis::MatchSummary s, analysis::SummarizeRcg(rcg_gz));
  KICKOFF_ASSIGN_OR_RETURN(FileDigest d, Sha256File(rcg_gz));
  KICKOFF_ASSIGN_OR_RETURN(msg::LeaseReply lease,
                           api.Lease(msg::LeaseRequest{"fixture", {TaskKind::kMatch}, 1}));
  if (lease.tasks.empty() || lease.tasks[0].batch != batch) {
    return Status::FailedPrecondition("no task of batch " + std::to_string(batch) + " to lease");
  }
  const msg::LeasedTask& t = lease.tasks[0];
  KICKOFF_RETURN_IF_ERROR(api.Upload(
      client::routes::ArtifactPut(t.id, "game.rcg.gz", t.attempt_id, d.size, d.sha256), rcg_gz));
  msg::MatchResult r;
  r.outcome = MatchOutcome::kCompleted;
  r.left_score = s.left_score;
  r.right_score = s.right_score;
  r.validity = {{"shows", s.shows}, {"last_cycle", s.last_time}, {"time_over", s.time_over}};
  r.provenance = {{"worker", "fixture"}, {"detail", "a stored log: " + rcg_gz}};
  msg::Completion done{t.attempt_id, true, "", {"game.rcg.gz"}, r.ToJson(), {}};
  KICKOFF_RETURN_IF_ERROR(api.Complete(t.id, done));
  return t.id;
}

Result<int> CompleteMatches(
    client::CoordinatorApi& api, int most,
    const std::function<msg::Completion(const msg::LeasedTask&)>& complete) {
  int done = 0;
  while (done < most) {
    KICKOFF_ASSIGN_OR_RETURN(msg::LeaseReply lease,
                             api.Lease(msg::LeaseRequest{"fixture", {TaskKind::kMatch}, 1}));
    if (lease.tasks.empty()) {
      break;
    }
    const msg::LeasedTask& t = lease.tasks[0];
    KICKOFF_RETURN_IF_ERROR(api.Complete(t.id, complete(t)));
    ++done;
  }
  return done;
}

}  // namespace kickoff::testing
