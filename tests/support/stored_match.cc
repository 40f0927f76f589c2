#include "tests/support/stored_match.h"

#include "analysis/match_summary.h"
#include "client/coordinator_api.h"
#include "core/messages.h"
#include "core/sha256.h"

namespace kickoff::testing {

Result<StoredMatch> StoreLoggedMatch(Cluster& cluster, const std::string& rcg_gz) {
  KICKOFF_ASSIGN_OR_RETURN(analysis::MatchSummary s, analysis::SummarizeRcg(rcg_gz));
  KICKOFF_ASSIGN_OR_RETURN(FileDigest d, Sha256File(rcg_gz));
  StoredMatch out;
  // One match: its task is the one leased (earlier batches' queued ones
  // would come first, so there must be none).
  out.batch = cluster.Submit(
      1, 3,
      {{"matchups",
        nlohmann::json::array({{{"left", "Cyrus2017"}, {"right", "Helios2017"}, {"rounds", 1}}})}},
      1);
  client::HttpCoordinator api(cluster.endpoint());
  KICKOFF_ASSIGN_OR_RETURN(msg::LeaseReply lease,
                           api.Lease(msg::LeaseRequest{"fixture", {TaskKind::kMatch}, 1}));
  if (lease.tasks.empty() || lease.tasks[0].batch != out.batch) {
    return Status::FailedPrecondition("no task of batch " + std::to_string(out.batch) +
                                      " to lease");
  }
  const msg::LeasedTask& t = lease.tasks[0];
  out.task = t.id;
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
  return out;
}

}  // namespace kickoff::testing
