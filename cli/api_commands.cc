#include "cli/api_commands.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "cli/exit_code.h"
#include "cli/preflight.h"
#include "client/routes.h"
#include "core/batch_spec.h"
#include "core/messages.h"
#include "core/server_spec.h"
#include "core/strict_json.h"
#include "core/team_spec.h"
#include "core/token_file.h"
#include "core/utf8.h"

namespace kickoff::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadFirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) {
    s.pop_back();
  }
  return s;
}

int Fail(std::ostream& err, const kickoff::Status& s) {
  err << "kickoff: " << s.message() << "\n";
  return ExitCodeFor(s);
}

std::string Clock(double seconds) {
  int64_t s = static_cast<int64_t>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", static_cast<long long>(s / 3600),
                static_cast<long long>(s / 60 % 60), static_cast<long long>(s % 60));
  return buf;
}

std::string ScoreOf(const msg::MatchRow& m) {
  if (!m.left_score || !m.right_score) {
    return "-";
  }
  std::string s = std::to_string(*m.left_score) + "-" + std::to_string(*m.right_score);
  if (m.left_penalty && m.right_penalty) {
    s += " (" + std::to_string(*m.left_penalty) + "-" + std::to_string(*m.right_penalty) + " pen)";
  }
  return s;
}

std::string Duration(const msg::MatchRow& m) {
  if (!m.duration_ms) {
    return "-";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1fs", static_cast<double>(*m.duration_ms) / 1000.0);
  return buf;
}

std::string LogOf(const msg::MatchRow& m, const std::string& root) {
  for (const msg::StoredArtifact& a : m.artifacts) {
    if (a.name == "game.rcg.gz") {
      // Where the coordinator keeps it, under its data directory.
      return (root.empty() ? "" : (fs::path(root) / "").string()) + "artifacts/" +
             std::to_string(m.task) + "/game.rcg.gz";
    }
  }
  return "-";
}

// Why a match did not complete: the runner's detail, else the task's last
// error; "" for a completed match.
std::string ReasonOf(const msg::MatchRow& m) {
  if (m.outcome == "completed") {
    return "";
  }
  for (const std::optional<std::string>* why : {&m.detail, &m.error}) {
    if (*why && !(*why)->empty()) {
      return **why;
    }
  }
  return "";
}

// The first line of text, cut to at most max bytes (on a UTF-8 boundary).
std::string ShortLine(const std::string& text, size_t max) {
  const std::string line = text.substr(0, text.find('\n'));
  return line.size() <= max ? ValidUtf8(line) : Utf8Head(line, max - 3) + "...";
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) {
    return s;
  }
  std::string q = "\"";
  for (char c : s) {
    q += c == '"' ? "\"\"" : std::string(1, c);
  }
  return q + "\"";
}

// A reply read into its type: the call's error, or the type's.
template <class T>
Result<T> Read(const Result<json>& reply, std::string_view what) {
  if (!reply.ok()) {
    return reply.status();
  }
  return T::FromJson(*reply, what);
}

}  // namespace

std::string ProgressLine(const msg::BatchStatus& b) {
  const msg::BatchStatus::Matches& m = b.matches;
  std::ostringstream line;
  line << b.name << " #" << b.id << ": " << m.done << "/" << m.planned << " done, " << m.failed
       << " failed, " << b.match_tasks.leased << " running";
  if (m.waiting_for_training > 0) {
    line << ", " << m.waiting_for_training << " wait for training";
  }
  if (m.not_played > 0) {
    line << ", " << m.not_played
         << (b.state == "cancelled" ? " not played (cancelled before training ended)"
                                    : " not played (their models were not trained)");
  }
  if (b.matches_per_hour) {
    line << ", " << std::fixed << std::setprecision(0) << *b.matches_per_hour << " matches/h";
  }
  if (b.eta_seconds && b.state == "running") {
    line << ", ETA " << Clock(*b.eta_seconds);
  }
  for (auto [kind, counts] : {std::pair{"extract", &b.extract_tasks}, std::pair{"train", &b.train_tasks}}) {
    if (counts->Total() > 0) {
      line << ", " << kind << " " << counts->done << "/" << counts->Total();
    }
  }
  return line.str();
}

Result<client::Endpoint> ResolveEndpoint(const ConnectFlags& flags) {
  std::string url = flags.url;
  std::string token_file = flags.token_file;
  if (url.empty() && std::getenv("KICKOFF_URL") != nullptr) {
    url = std::getenv("KICKOFF_URL");
  }
  if (token_file.empty() && std::getenv("KICKOFF_TOKEN_FILE") != nullptr) {
    token_file = std::getenv("KICKOFF_TOKEN_FILE");
  }
  if (url.empty()) {
    std::string addr = ReadFirstLine("./kickoff-data/kickoffd.addr");
    url = addr.empty() ? "127.0.0.1:7700" : addr;
  }
  if (token_file.empty() && fs::exists("./kickoff-data/token")) {
    token_file = "./kickoff-data/token";
  }
  KICKOFF_ASSIGN_OR_RETURN(client::Endpoint e, client::Endpoint::Parse(url));
  if (!token_file.empty()) {
    KICKOFF_ASSIGN_OR_RETURN(e.token, ReadTokenFile(token_file));
  }
  return e;
}

Result<json> BuildSubmitBody(const SubmitFlags& flags, std::vector<std::string>* problems,
                             BatchSpec* parsed) {
  KICKOFF_ASSIGN_OR_RETURN(json spec_doc, ReadStrictJsonFile(flags.spec));
  KICKOFF_ASSIGN_OR_RETURN(BatchSpec spec, ParseBatchSpec(spec_doc, flags.spec));
  if (flags.teams.empty()) {
    return kickoff::Status::InvalidArgument("--teams FILE is required (a team registry, e.g. configs/teams/minisim.json)");
  }
  KICKOFF_ASSIGN_OR_RETURN(TeamRegistry teams, TeamRegistry::Load(flags.teams));
  KICKOFF_RETURN_IF_ERROR(ValidateBatch(spec, flags.spec, teams));
  KICKOFF_ASSIGN_OR_RETURN(std::string server_path, FindServerProfile(flags.spec, spec, flags.server));
  KICKOFF_ASSIGN_OR_RETURN(ServerSpec server, LoadServerSpec(server_path));
  if (problems != nullptr) {
    *problems = PreflightProblems(spec, teams, server, server_path);
  }
  json body = {{"spec", spec_doc}, {"teams", teams.ToJson()}, {"server", server.ToJson()}};
  if (!flags.label.empty()) {
    std::string label = flags.label;  // "{name}" stands for the batch's name
    for (size_t at; (at = label.find("{name}")) != std::string::npos;) {
      label.replace(at, 6, spec.name);
    }
    body["label"] = label;
  }
  if (parsed != nullptr) {
    *parsed = std::move(spec);
  }
  return body;
}

int Submit(client::ApiClient& api, const SubmitFlags& flags, bool wait, std::ostream& out, std::ostream& err) {
  std::vector<std::string> problems;
  auto body = BuildSubmitBody(flags, &problems);
  if (!body.ok()) {
    err << body.status().message() << "\n";
    return 2;
  }
  // The workers may be other hosts, where the programs are: warnings, unless --strict.
  for (const std::string& p : problems) {
    err << (flags.strict ? "" : "warning: ") << p << "\n";
  }
  if (flags.strict && !problems.empty()) {
    err << "kickoff submit: not submitted (--strict): the batch cannot start here\n";
    return 2;
  }
  Result<msg::Submitted> r = Read<msg::Submitted>(api.Call("POST", client::routes::Batches(), *body), "the submission's reply");
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  out << "submitted batch " << r->id << " (" << r->name << ", " << r->matches << " matches"
      << (r->label ? ", label " + *r->label : "") << ")" << std::endl;
  return wait ? Watch(api, r->id, out, err) : 0;
}

int Batches(client::ApiClient& api, const std::string& label, int64_t last, const std::string& format,
            std::ostream& out, std::ostream& err) {
  if (format != "text" && format != "json" && format != "ids") {
    err << "--format: \"" << format << "\" is not one of text, json, ids\n";
    return 2;
  }
  if (last < 0) {
    err << "--last: must not be negative\n";
    return 2;
  }
  auto r = api.Call("GET", client::routes::BatchList(
                               last, label.empty() ? std::nullopt : std::optional(label)));
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  if (format == "json") {
    out << DumpJson(*r, 2) << "\n";
    return 0;
  }
  Result<msg::BatchList> list = msg::BatchList::FromJson(*r, "the batch list");
  if (!list.ok()) {
    return Fail(err, list.status());
  }
  if (format == "ids") {
    for (const msg::BatchRow& b : list->batches) {
      out << b.id << "\n";
    }
    return 0;
  }
  out << std::left << std::setw(6) << "id" << std::setw(34) << "name" << std::setw(24) << "label" << std::setw(12)
      << "matches" << "state\n";
  for (const msg::BatchRow& b : list->batches) {
    out << std::left << std::setw(6) << b.id << std::setw(34) << b.name << std::setw(24)
        << b.label.value_or("-") << std::setw(12)
        << (std::to_string(b.matches_done) + "/" + std::to_string(b.matches_planned)) << b.State()
        << "\n";
  }
  return 0;
}

int PrintStatus(client::ApiClient& api, const std::string& batch, std::ostream& out, std::ostream& err) {
  if (batch.empty()) {
    return Batches(api, "", 20, "text", out, err);
  }
  Result<msg::BatchStatus> r = Read<msg::BatchStatus>(
      api.Call("GET", client::routes::Batch(batch)), "the batch's status");
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  out << ProgressLine(*r) << " [" << r->state << "]\n";
  return 0;
}

int Watch(client::ApiClient& api, int64_t batch, std::ostream& out, std::ostream& err) {
  const bool tty = ::isatty(STDOUT_FILENO) != 0 && &out == &std::cout;
  std::string last;
  auto last_print = std::chrono::steady_clock::now() - std::chrono::hours(1);
  msg::BatchStatus b;
  while (true) {
    Result<msg::BatchStatus> r = Read<msg::BatchStatus>(
        api.Call("GET", client::routes::Batch(std::to_string(batch))), "the batch's status");
    if (!r.ok()) {
      return Fail(err, r.status());
    }
    b = std::move(*r);
    std::string line = ProgressLine(b);
    const bool over = b.state != "running";
    auto now = std::chrono::steady_clock::now();
    if (tty) {
      out << "\r\033[K" << line << std::flush;
    } else if (line != last && (over || now - last_print > std::chrono::seconds(5))) {
      out << line << "\n" << std::flush;
      last_print = now;
    }
    last = line;
    if (over) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(tty ? 250 : 1000));
  }
  if (tty) {
    out << "\n";
  }
  Result<msg::BatchResults> res = Read<msg::BatchResults>(
      api.Call("GET", client::routes::BatchResults(std::to_string(batch))), "the batch's results");
  if (!res.ok()) {
    return Fail(err, res.status());
  }
  int64_t completed = 0, total = 0;
  for (const msg::MatchRow& m : res->matches) {
    ++total;
    completed += m.outcome == "completed" ? 1 : 0;
  }
  // Matches after training that were never queued (their model was not
  // trained, or the batch was cancelled first) have no row but count.
  total += b.matches.not_played;
  out << "batch " << batch << " " << b.state << ": " << completed << " of " << total
      << " matches completed\n";
  out << OutcomeSummary(*res);
  return completed == total ? 0 : 1;
}

namespace {

// POST /v1/batches/B/ACTION, whose reply counts the tasks it changed under `key`.
int ChangeBatch(client::ApiClient& api, const std::string& batch, const std::string& action,
                const char* key, const std::string& done, std::ostream& out, std::ostream& err) {
  auto r = api.Call("POST", client::routes::BatchAction(batch, action), json::object());
  Result<msg::BatchChanged> c = r.ok() ? msg::BatchChanged::FromJson(*r, key, "the " + action + " reply")
                                       : Result<msg::BatchChanged>(r.status());
  if (!c.ok()) {
    return Fail(err, c.status());
  }
  out << "batch " << batch << ": " << c->tasks << " " << done << "\n";
  return 0;
}

}  // namespace

int Cancel(client::ApiClient& api, const std::string& batch, std::ostream& out, std::ostream& err) {
  return ChangeBatch(api, batch, "cancel", "cancelled_tasks", "tasks cancelled", out, err);
}

int Retry(client::ApiClient& api, const std::string& batch, std::ostream& out, std::ostream& err) {
  return ChangeBatch(api, batch, "retry", "requeued_tasks", "failed tasks queued again", out, err);
}

std::string OutcomeSummary(const msg::BatchResults& results) {
  std::map<std::string, int64_t> counts;
  // outcome -> first line of each distinct reason, in the order first seen, with its count.
  std::map<std::string, std::vector<std::pair<std::string, int64_t>>> reasons;
  for (const msg::MatchRow& m : results.matches) {
    const std::string& state = m.state;
    std::string outcome = m.outcome.value_or("");
    if (outcome.empty()) {
      if (state != "failed" && state != "cancelled") {
        continue;  // still to be played
      }
      outcome = state;
    }
    ++counts[outcome];
    const std::string reason = ShortLine(ReasonOf(m), 200);
    if (reason.empty() && outcome == "completed") {
      continue;
    }
    auto& seen = reasons[outcome];
    auto it = std::find_if(seen.begin(), seen.end(), [&](const auto& r) { return r.first == reason; });
    if (it == seen.end()) {
      seen.emplace_back(reason, 1);
    } else {
      ++it->second;
    }
  }
  if (counts.empty()) {
    return "";
  }
  std::ostringstream out;
  out << "outcomes:";
  const char* sep = " ";
  for (const auto& [outcome, n] : counts) {
    out << sep << n << " " << outcome;
    sep = ", ";
  }
  out << "\n";
  for (const auto& [outcome, seen] : reasons) {
    for (const auto& [reason, n] : seen) {
      out << "  " << outcome << " (" << n << (n == 1 ? " match" : " matches") << "): "
          << (reason.empty() ? "no reason recorded" : reason) << "\n";
    }
  }
  return out.str();
}

Result<std::string> FormatResults(const msg::BatchResults& results, const std::string& format,
                                  const std::string& log_root) {
  std::ostringstream out;
  const std::vector<msg::MatchRow>& ms = results.matches;
  if (format == "json") {
    json rows = json::array();
    for (const msg::MatchRow& m : ms) {
      rows.push_back(msg::BatchResults::RowJson(m));
    }
    return DumpJson(rows, 2) + "\n";
  }
  if (format == "csv") {
    out << "index,left,right,left_score,right_score,left_penalty,right_penalty,outcome,state,duration_s,log,"
           "worker,reason\n";
    auto num = [](const std::optional<int64_t>& v) { return v ? std::to_string(*v) : ""; };
    for (const msg::MatchRow& m : ms) {
      out << m.index << "," << CsvField(m.left) << "," << CsvField(m.right) << "," << num(m.left_score)
          << "," << num(m.right_score) << "," << num(m.left_penalty) << "," << num(m.right_penalty)
          << "," << m.outcome.value_or("") << "," << m.state << ","
          << (m.duration_ms ? std::to_string(static_cast<double>(*m.duration_ms) / 1000.0) : "") << ","
          << (LogOf(m, log_root) == "-" ? "" : CsvField(LogOf(m, log_root))) << ","
          << m.worker.value_or("") << "," << CsvField(ShortLine(ReasonOf(m), 1000)) << "\n";
    }
    return out.str();
  }
  if (format != "text" && format != "md") {
    return kickoff::Status::InvalidArgument("--format takes text, csv, json or md, not '" + format + "'");
  }
  const bool md = format == "md";
  const std::vector<std::string> head = {"#",        "left",   "right", "score", "outcome",
                                         "duration", "worker", "log",   "reason"};
  std::vector<std::vector<std::string>> rows;
  for (const msg::MatchRow& m : ms) {
    std::string reason = ShortLine(ReasonOf(m), 60);
    if (md) {
      for (size_t at = 0; (at = reason.find('|', at)) != std::string::npos; at += 2) {
        reason.replace(at, 1, "\\|");
      }
    }
    rows.push_back({std::to_string(m.index), m.left, m.right, ScoreOf(m), m.outcome.value_or(m.state),
                    Duration(m), m.worker.value_or("-"), LogOf(m, log_root),
                    reason.empty() ? "-" : reason});
  }
  std::vector<size_t> w(head.size());
  for (size_t c = 0; c < head.size(); ++c) {
    w[c] = head[c].size();
    for (const auto& r : rows) {
      w[c] = std::max(w[c], r[c].size());
    }
  }
  auto line = [&](const std::vector<std::string>& r) {
    for (size_t c = 0; c < r.size(); ++c) {
      if (md) {
        out << "| " << r[c] << " ";
      } else {
        out << std::left << std::setw(static_cast<int>(w[c]) + 2) << r[c];
      }
    }
    out << (md ? "|\n" : "\n");
  };
  line(head);
  if (md) {
    for (size_t c = 0; c < head.size(); ++c) {
      out << "|---";
    }
    out << "|\n";
  }
  for (const auto& r : rows) {
    line(r);
  }
  return out.str();
}

int Results(client::ApiClient& api, const std::string& batch, const std::string& format, std::ostream& out,
            std::ostream& err, const std::string& log_root) {
  if (format != "text" && format != "md" && format != "csv" && format != "json") {
    err << "--format takes text, csv, json or md, not '" << format << "'\n";
    return 2;
  }
  Result<msg::BatchResults> r = Read<msg::BatchResults>(
      api.Call("GET", client::routes::BatchResults(batch)), "the batch's results");
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  auto text = FormatResults(*r, format, log_root);
  if (!text.ok()) {
    err << text.status().message() << "\n";
    return 2;
  }
  out << *text;
  return 0;
}

Result<std::string> FormatDatasets(const msg::DatasetList& datasets, const std::string& format) {
  if (format == "json") {
    return DumpJson(datasets.ToJson(), 2) + "\n";
  }
  if (format != "text") {
    return kickoff::Status::InvalidArgument("--format: \"" + format + "\" is not one of text, json");
  }
  if (datasets.datasets.empty()) {
    return std::string("no dataset shards yet\n");
  }
  std::ostringstream o;
  char line[160];
  std::snprintf(line, sizeof line, "%-20s %-5s %10s %7s  %s\n", "team", "level", "samples", "shards", "batches");
  o << line;
  for (const msg::DatasetSum& d : datasets.datasets) {
    std::string batches;
    for (int64_t b : d.batches) {
      if (!batches.empty()) {
        batches += ',';
      }
      batches += std::to_string(b);
    }
    std::snprintf(line, sizeof line, "%-20s %-5s %10lld %7lld  %s\n", d.team.c_str(),
                  std::string(Name(d.level)).c_str(), static_cast<long long>(d.samples),
                  static_cast<long long>(d.shards), batches.c_str());
    o << line;
  }
  return o.str();
}

int Datasets(client::ApiClient& api, const std::string& team, const std::string& batch, const std::string& format,
             std::ostream& out, std::ostream& err) {
  client::routes::DatasetQuery q;
  if (!team.empty()) {
    q.team = team;
  }
  if (!batch.empty()) {
    q.batch = batch;
  }
  Result<msg::DatasetList> r =
      Read<msg::DatasetList>(api.Call("GET", client::routes::Datasets(q)), "the datasets");
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  auto text = FormatDatasets(*r, format);
  if (!text.ok()) {
    err << text.status().message() << "\n";
    return 2;
  }
  out << *text;
  return 0;
}

std::string SummaryTable(const msg::BatchResults& results) {
  struct Row {
    int64_t n = 0, gf = 0, ga = 0, w = 0, d = 0, l = 0;
  };
  // The first team of a pairing (in order of appearance) is the one whose view is shown.
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, Row> rows;
  int64_t left_out = 0;
  for (const msg::MatchRow& m : results.matches) {
    const std::string& a = m.left;
    const std::string& b = m.right;
    auto key = std::make_pair(a, b);
    bool flipped = false;
    if (rows.count(key) == 0 && rows.count({b, a}) != 0) {
      key = {b, a};
      flipped = true;
    } else if (rows.count(key) == 0) {
      order.push_back(key);
      rows[key];
    }
    if (m.outcome != "completed" || !m.left_score || !m.right_score) {
      ++left_out;
      continue;
    }
    int64_t gf = *m.left_score, ga = *m.right_score;
    if (flipped) {
      std::swap(gf, ga);
    }
    Row& r = rows[key];
    ++r.n;
    r.gf += gf;
    r.ga += ga;
    (gf > ga ? r.w : (gf == ga ? r.d : r.l))++;
  }
  // Name columns as wide as their longest name (at least the old 30 and 16), two spaces apart.
  size_t team_w = 28, opp_w = 14;
  for (const auto& key : order) {
    team_w = std::max(team_w, key.first.size());
    opp_w = std::max(opp_w, key.second.size());
  }
  const int tw = static_cast<int>(team_w) + 2, ow = static_cast<int>(opp_w) + 2;
  std::ostringstream out;
  out << std::left << std::setw(tw) << "team" << std::setw(ow) << "opponent" << std::setw(9) << "matches"
      << std::setw(16) << "for - against" << "W-D-L\n";
  for (const auto& key : order) {
    const Row& r = rows[key];
    char score[48] = "-";
    if (r.n > 0) {
      std::snprintf(score, sizeof score, "%.2f - %.2f", static_cast<double>(r.gf) / r.n, static_cast<double>(r.ga) / r.n);
    }
    out << std::left << std::setw(tw) << key.first << std::setw(ow) << key.second << std::setw(9) << r.n
        << std::setw(16) << score << r.w << "-" << r.d << "-" << r.l << "\n";
  }
  if (left_out > 0) {
    out << left_out << " matches did not complete and are left out\n";
  }
  return out.str();
}


}  // namespace kickoff::cli
