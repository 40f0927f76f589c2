// The coordinator's read views (the JSON of GET /v1/batches, /v1/batches/B,
// /v1/batches/B/results, /v1/models, /v1/datasets) and its metrics text
// (GET /metrics): Coordinator's methods that only read.
#include <algorithm>
#include <set>
#include <sstream>
#include <tuple>

#include "core/messages.h"
#include "core/names.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/follow_ups.h"

namespace kickoff::orchestrator {
namespace {

using nlohmann::json;

msg::TaskCounts CountsOf(const db::Progress& p, TaskKind k) {
  return {p.Count(k, TaskState::kQueued),    p.Count(k, TaskState::kLeased),
          p.Count(k, TaskState::kDone),      p.Count(k, TaskState::kFailed),
          p.Count(k, TaskState::kCancelled), p.Count(k, TaskState::kNotNeeded)};
}

// A stored JSON object with only the top-level members named kept: the
// others are scanned but never built (a results table of 10,000 rows reads
// three members of each row's 2 KB provenance and one of its payload).
json ParseKeeping(const std::string& text, std::initializer_list<std::string_view> keep) {
  const auto filter = [&](int depth, json::parse_event_t event, json& parsed) {
    if (depth == 1 && event == json::parse_event_t::key) {
      const std::string* key = parsed.get_ptr<const std::string*>();
      return key != nullptr && std::find(keep.begin(), keep.end(), *key) != keep.end();
    }
    return true;
  };
  return json::parse(text, filter, false);
}

// What the batch plays on (msg::BatchSetup); none for a spec this version
// did not write.
std::optional<msg::BatchSetup> SetupOf(const BatchPlan* plan) {
  if (plan == nullptr) {
    return std::nullopt;
  }
  msg::BatchSetup s;
  s.server_profile = plan->server.name;
  s.server_digest = ServerDigest(plan->server);
  for (const MatchupSpec& m : plan->spec.matchups) {
    for (const std::string* team : {&m.left, &m.right}) {
      if (const TeamSpec* t = plan->teams.Find(*team)) {
        s.programs[*team] = ProgramDigest(*t);
      }
    }
  }
  return s;
}

// A row of the results without provenance, timings or artifacts.
msg::MatchRow BriefRowOf(db::Store::BriefMatch& m) {
  msg::MatchRow row;
  row.task = m.task_id;
  row.index = m.seq;
  row.state = std::string(Name(m.state));
  row.attempts = m.attempts;
  row.left = std::move(m.left);
  row.right = std::move(m.right);
  row.seed = m.seed;
  if (m.started_at && m.finished_at) {
    row.duration_ms = *m.finished_at - *m.started_at;
    row.finished_at_ms = *m.finished_at;
  }
  row.error = std::move(m.last_error);
  if (m.outcome) {
    row.outcome = std::string(Name(*m.outcome));
    row.left_score = m.left_score;
    row.right_score = m.right_score;
    row.left_penalty = m.left_penalty;
    row.right_penalty = m.right_penalty;
    row.port = m.port;
    row.worker = std::move(m.worker);
    row.detail = std::move(m.detail);
  }
  return row;
}

struct Rate {
  std::optional<double> matches_per_hour, eta_seconds;
};

// Matches per hour since the batch's first match started (to its end, or
// now), and the time the rest would take at that rate; none before a match
// is done. `ended` counts the matches done, failed, cancelled or not needed.
Rate RateOf(const db::BatchRow& b, const db::Store::MatchTimes& t, int64_t done, int64_t ended,
            int64_t planned, int64_t now_ms) {
  Rate r;
  if (t.first_started && done > 0) {
    const int64_t end = b.finished_at ? *b.finished_at : now_ms;
    const double hours = std::max<double>(1.0, static_cast<double>(end - *t.first_started)) / 3.6e6;
    const double rate = static_cast<double>(done) / hours;
    r.matches_per_hour = rate;
    r.eta_seconds = b.finished_at ? 0.0 : static_cast<double>(planned - ended) / rate * 3600.0;
  }
  return r;
}

}  // namespace

Result<json> Coordinator::ListBatches(const std::optional<std::string>& label, int64_t last,
                                      int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::BatchRow> rows, store_->ListBatches(label, last));
  msg::BatchList list;
  for (const auto& b : rows) {
    KICKOFF_ASSIGN_OR_RETURN(db::Progress p, store_->GetProgress(b.id));
    msg::BatchRow row;
    row.id = b.id;
    row.name = b.name;
    row.label = b.label;
    row.created_at = b.created_at;
    row.finished_at = b.finished_at;
    row.cancelled = b.cancelled_at.has_value();
    row.matches = p.Total(TaskKind::kMatch);
    row.matches_planned = PlannedMatchesOf(b, row.matches).planned;
    row.matches_done = p.Count(TaskKind::kMatch, TaskState::kDone);
    row.matches_failed = p.Count(TaskKind::kMatch, TaskState::kFailed);
    KICKOFF_ASSIGN_OR_RETURN(db::Store::MatchTimes t, store_->GetMatchTimes(b.id));
    const int64_t ended = row.matches_done + row.matches_failed +
                          p.Count(TaskKind::kMatch, TaskState::kCancelled) +
                          p.Count(TaskKind::kMatch, TaskState::kNotNeeded);
    const Rate rate = RateOf(b, t, row.matches_done, ended, row.matches_planned, now_ms);
    row.matches_per_hour = rate.matches_per_hour;
    row.eta_seconds = rate.eta_seconds;
    if (Result<std::shared_ptr<const BatchPlan>> plan = PlanOf(b); plan.ok() && *plan) {
      row.null_test = (*plan)->spec.null_test;
    }
    list.batches.push_back(std::move(row));
  }
  return list.ToJson();
}

Result<json> Coordinator::ShowBatch(int64_t batch_id, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
  KICKOFF_ASSIGN_OR_RETURN(db::Progress p, store_->GetProgress(batch_id));
  KICKOFF_ASSIGN_OR_RETURN(db::Store::MatchTimes t, store_->GetMatchTimes(batch_id));
  msg::BatchStatus s;
  s.id = b.id;
  s.name = b.name;
  s.label = b.label;
  s.created_at = b.created_at;
  s.finished_at = b.finished_at;
  s.cancelled_at = b.cancelled_at;
  s.state = b.cancelled_at ? "cancelled" : (b.finished_at ? "finished" : "running");
  s.match_tasks = CountsOf(p, TaskKind::kMatch);
  s.extract_tasks = CountsOf(p, TaskKind::kExtract);
  s.train_tasks = CountsOf(p, TaskKind::kTrain);
  s.matches.total = p.Total(TaskKind::kMatch);
  s.matches.done = p.Count(TaskKind::kMatch, TaskState::kDone);
  s.matches.failed = p.Count(TaskKind::kMatch, TaskState::kFailed);
  s.matches.cancelled = p.Count(TaskKind::kMatch, TaskState::kCancelled);
  s.matches.not_needed = p.Count(TaskKind::kMatch, TaskState::kNotNeeded);
  s.spec = json::parse(b.spec);
  KICKOFF_ASSIGN_OR_RETURN(s.sequential, SequentialViewOf(b, now_ms));
  if (Result<std::shared_ptr<const BatchPlan>> plan = PlanOf(b); plan.ok()) {
    s.setup = SetupOf(plan->get());
  }
  const PlannedMatches later = PlannedMatchesOf(b, s.matches.total);
  s.matches.planned = later.planned;
  s.matches.waiting_for_training = later.waiting_for_training;
  s.matches.not_played = later.not_played;
  const Rate rate =
      RateOf(b, t, s.matches.done,
             s.matches.done + s.matches.failed + s.matches.cancelled + s.matches.not_needed,
             s.matches.planned, now_ms);
  s.matches_per_hour = rate.matches_per_hour;
  s.eta_seconds = rate.eta_seconds;
  return s.ToJson();
}

Result<msg::MatchRow> Coordinator::RowOf(const db::TaskRow& t, const db::MatchResultRow* result) {
  msg::MatchRow row;
  row.task = t.id;
  row.index = t.seq;
  row.state = std::string(Name(t.state));
  row.attempts = t.attempts;
  {
    // Only the match of the stored payload: a read view need not check
    // the team entries and profile again for every row.
    Diagnostics ignored("stored payload");
    const json payload = ParseKeeping(t.payload, {"match"});
    ObjectReader pr(payload, "", ignored);
    if (const json* m = pr.Object("match", false)) {
      const MatchSpec match = ReadMatchSpec(*m, "/match", ignored);
      row.left = match.left;
      row.right = match.right;
      row.seed = static_cast<int64_t>(match.seed);
    }
  }
  if (t.started_at && t.finished_at) {
    row.duration_ms = *t.finished_at - *t.started_at;
    row.finished_at_ms = *t.finished_at;
  }
  row.error = t.last_error;
  if (result != nullptr) {
    const db::MatchResultRow& r = *result;
    row.outcome = std::string(Name(r.outcome));
    row.left_score = r.left_score;
    row.right_score = r.right_score;
    row.left_penalty = r.left_penalty;
    row.right_penalty = r.right_penalty;
    row.validity = json::parse(r.validity, nullptr, false);
    const json provenance = json::parse(r.provenance, nullptr, false);
    Diagnostics ignored("stored");  // the result's parts were checked when they were stored
    ObjectReader vr(provenance, "", ignored);
    int64_t port = 0;
    std::string detail, worker;
    if (vr.Int("port", &port, false)) {
      row.port = port;
    }
    if (vr.String("detail", &detail, false)) {
      row.detail = detail;
    }
    if (vr.String("worker", &worker, false)) {
      row.worker = worker;
    }
    row.timings = json::parse(r.timings, nullptr, false);
    row.provenance = provenance;
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ArtifactRow> arts, store_->ListArtifacts(t.id));
  for (const auto& a : arts) {
    row.artifacts.push_back({a.name, a.size, a.sha256, a.location == "shared" ? a.path : ""});
  }
  return row;
}

Result<msg::BatchResults> Coordinator::BriefResults(int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
  (void)b;
  msg::BatchResults view;
  view.batch = batch_id;
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::Store::BriefMatch> rows,
                           store_->ListBriefMatches(batch_id));
  for (db::Store::BriefMatch& m : rows) {
    view.matches.push_back(BriefRowOf(m));
  }
  return view;
}

Result<json> Coordinator::Results(int64_t batch_id, bool brief) {
  if (brief) {
    KICKOFF_ASSIGN_OR_RETURN(msg::BatchResults view, BriefResults(batch_id));
    return view.ToJson();
  }
  KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
  (void)b;
  msg::BatchResults view;
  view.batch = batch_id;
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::TaskRow> tasks,
                           store_->ListTasks(batch_id, TaskKind::kMatch));
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::MatchResultRow> results,
                           store_->ListMatchResults(batch_id));
  std::map<int64_t, const db::MatchResultRow*> by_task;
  for (const auto& r : results) {
    by_task[r.task_id] = &r;
  }
  for (const auto& t : tasks) {
    auto it = by_task.find(t.id);
    KICKOFF_ASSIGN_OR_RETURN(msg::MatchRow row,
                             RowOf(t, it == by_task.end() ? nullptr : it->second));
    view.matches.push_back(std::move(row));
  }
  return view.ToJson();
}

Result<json> Coordinator::Match(int64_t task_id) {
  Result<db::TaskRow> t = store_->GetTask(task_id);
  if (!t.ok() || t->kind != TaskKind::kMatch) {
    return Status::NotFound("no match task " + std::to_string(task_id));
  }
  KICKOFF_ASSIGN_OR_RETURN(std::optional<db::MatchResultRow> r, store_->GetMatchResult(task_id));
  KICKOFF_ASSIGN_OR_RETURN(msg::MatchRow row, RowOf(*t, r ? &*r : nullptr));
  msg::BatchResults view;
  view.batch = t->batch_id;
  view.matches.push_back(std::move(row));
  return view.ToJson();
}

Result<json> Coordinator::Models(const std::optional<std::string>& team,
                                 const std::vector<int64_t>& batches, bool with_curves) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ModelRow> rows, store_->ListModels(team));
  msg::ModelList list;
  for (const auto& m : rows) {
    if (!batches.empty() &&
        std::find(batches.begin(), batches.end(), m.batch_id) == batches.end()) {
      continue;
    }
    msg::ModelListed row;
    row.task = m.task_id;
    row.batch = m.batch_id;
    row.team = m.team;
    row.level = m.level;
    row.sampling = m.sampling;
    row.samples = m.samples;
    row.artifact = m.path.substr(m.path.rfind('/') + 1);
    row.created_at = m.created_at;
    row.metrics = json::parse(m.metrics, nullptr, false);
    if (!with_curves && row.metrics.is_object()) {
      row.metrics.erase("curve");
      row.metrics.erase("confusion");
    }
    list.models.push_back(std::move(row));
  }
  return list.ToJson();
}

Result<json> Coordinator::Datasets(const std::optional<std::string>& team,
                                   std::optional<int64_t> batch_id, bool with_shards) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ShardRow> rows,
                           store_->ListShards(team, std::nullopt, batch_id));
  struct Sum {
    int64_t samples = 0, shards = 0;
    std::set<int64_t> batches;
  };
  // By team, sampling and level.
  std::map<std::tuple<std::string, int, int>, Sum> sums;
  msg::DatasetList list;
  if (with_shards) {
    list.shards.emplace();
  }
  for (const auto& r : rows) {
    Sum& s = sums[{r.team, static_cast<int>(r.sampling), static_cast<int>(r.level)}];
    s.samples += r.samples;
    ++s.shards;
    s.batches.insert(r.batch_id);
    if (with_shards) {
      list.shards->push_back({r.task_id, r.batch_id, r.team, r.level, r.samples,
                              r.path.substr(r.path.rfind('/') + 1), r.sampling});
    }
  }
  for (const auto& [key, s] : sums) {
    const auto& [name, sampling, level] = key;
    list.datasets.push_back({name, static_cast<FeatureLevel>(level),
                             static_cast<Sampling>(sampling), s.samples, s.shards,
                             std::vector<int64_t>(s.batches.begin(), s.batches.end())});
  }
  return list.ToJson();
}

std::string Coordinator::Metrics() {
  const ArtifactStaging::Counters& staged = staging_.counters();
  std::ostringstream out;
  out << "# HELP kickoff_tasks Tasks by kind and state.\n# TYPE kickoff_tasks gauge\n";
  if (auto p = store_->GetTotalProgress(); p.ok()) {
    for (TaskKind k : {TaskKind::kMatch, TaskKind::kExtract, TaskKind::kTrain}) {
      for (TaskState s : {TaskState::kQueued, TaskState::kLeased, TaskState::kDone,
                          TaskState::kFailed, TaskState::kCancelled}) {
        out << "kickoff_tasks{kind=\"" << Name(k) << "\",state=\"" << Name(s) << "\"} "
            << p->Count(k, s) << "\n";
      }
    }
  }
  out << "# HELP kickoff_match_results Stored match results by outcome.\n# TYPE "
         "kickoff_match_results gauge\n";
  if (auto o = store_->CountOutcomes(); o.ok()) {
    for (const auto& [outcome, n] : *o) {
      out << "kickoff_match_results{outcome=\"" << outcome << "\"} " << n << "\n";
    }
  }
  out << "# HELP kickoff_matches_reported_total Match reports received since start, by outcome.\n"
         "# TYPE kickoff_matches_reported_total counter\n";
  for (const auto& [outcome, n] : matches_by_outcome_) {
    out << "kickoff_matches_reported_total{outcome=\"" << outcome << "\"} " << n << "\n";
  }
  out << "# HELP kickoff_task_duration_seconds Lease-to-completion time of tasks since start.\n"
         "# TYPE kickoff_task_duration_seconds summary\n";
  for (const auto& [kind, sc] : durations_) {
    out << "kickoff_task_duration_seconds_sum{kind=\"" << kind << "\"} " << sc.first << "\n";
    out << "kickoff_task_duration_seconds_count{kind=\"" << kind << "\"} " << sc.second << "\n";
  }
  out << "# HELP kickoff_uploads_resumed_total Uploads resumed where an earlier connection left "
         "off.\n"
         "# TYPE kickoff_uploads_resumed_total counter\n"
      << "kickoff_uploads_resumed_total " << staged.uploads_resumed << "\n"
      << "# HELP kickoff_staged_attempts_dropped_total Attempts whose staged uploads were removed "
         "because they can no longer complete (expired, given back, cancelled).\n"
         "# TYPE kickoff_staged_attempts_dropped_total counter\n"
      << "kickoff_staged_attempts_dropped_total " << staged.attempts_dropped << "\n"
      << "# HELP kickoff_upload_bytes_resumed_total Bytes that resumed uploads did not send "
         "again.\n"
         "# TYPE kickoff_upload_bytes_resumed_total counter\n"
      << "kickoff_upload_bytes_resumed_total " << staged.bytes_resumed << "\n"
      << "# HELP kickoff_upload_parts_total Partial uploads of files still being written (logs "
         "while their match runs)\n"
         "# TYPE kickoff_upload_parts_total counter\n"
      << "kickoff_upload_parts_total " << staged.parts_received << "\n"
      << "# HELP kickoff_upload_part_bytes_total Bytes that arrived in partial uploads\n"
         "# TYPE kickoff_upload_part_bytes_total counter\n"
      << "kickoff_upload_part_bytes_total " << staged.bytes_in_parts << "\n"
      << "# HELP kickoff_upload_bytes_rehashed_total Bytes of parts hashed again by the upload "
         "that went on with them (no kept hash: a resumption, a part cut off, a restart)\n"
         "# TYPE kickoff_upload_bytes_rehashed_total counter\n"
      << "kickoff_upload_bytes_rehashed_total " << staged.bytes_reread << "\n";
  SharedMetrics(out);
  return out.str();
}

}  // namespace kickoff::orchestrator
