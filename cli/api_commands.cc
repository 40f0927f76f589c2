#include "cli/api_commands.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "cli/preflight.h"
#include "client/routes.h"
#include "core/batch_spec.h"
#include "core/exit_code.h"
#include "core/messages.h"
#include "core/printable.h"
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

// A coordinator's reasons are its text, and may quote what a worker sent.
int Fail(std::ostream& err, const kickoff::Status& s) {
  err << "kickoff: " << PrintableLines(s.message()) << "\n";
  return ExitCodeFor(s);
}

}  // namespace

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
    return kickoff::Status::InvalidArgument(
        "--teams FILE is required (a team registry, e.g. configs/teams/minisim.json)");
  }
  KICKOFF_ASSIGN_OR_RETURN(TeamRegistry teams, TeamRegistry::Load(flags.teams));
  KICKOFF_RETURN_IF_ERROR(ValidateBatch(spec, flags.spec, teams));
  KICKOFF_ASSIGN_OR_RETURN(std::string server_path,
                           FindServerProfile(flags.spec, spec, flags.server));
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

int Submit(client::CoordinatorApi& api, const SubmitFlags& flags, bool wait, std::ostream& out,
           std::ostream& err) {
  std::vector<std::string> problems;
  auto body = BuildSubmitBody(flags, &problems);
  if (!body.ok()) {
    err << PrintableLines(body.status().message()) << "\n";
    return 2;
  }
  // The workers may be other hosts, where the programs are: warnings, unless --strict.
  for (const std::string& p : problems) {
    err << (flags.strict ? "" : "warning: ") << PrintableLines(p) << "\n";
  }
  if (flags.strict && !problems.empty()) {
    err << "kickoff submit: not submitted (--strict): the batch cannot start here\n";
    return 2;
  }
  Result<msg::Submitted> r = api.Submit(*body);
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  out << "submitted batch " << r->id << " (" << Printable(r->name) << ", " << r->matches
      << " matches" << (r->label ? ", label " + Printable(*r->label) : "") << ")" << std::endl;
  return wait ? Watch(api, r->id, out, err) : 0;
}

int Batches(client::CoordinatorApi& api, const std::string& label, int64_t last,
            const std::string& format, std::ostream& out, std::ostream& err) {
  const Result<reports::Format> f =
      format == "ids" ? reports::Format::kText : reports::ParseFormat(format);
  if (!f.ok()) {
    err << "--format: \"" << format << "\" is not one of text, md, csv, json, ids\n";
    return 2;
  }
  if (last < 0) {
    err << "--last: must not be negative\n";
    return 2;
  }
  Result<msg::BatchList> list =
      api.Batches(last, label.empty() ? std::nullopt : std::optional(label));
  if (!list.ok()) {
    return Fail(err, list.status());
  }
  if (format == "ids") {
    for (const msg::BatchRow& b : list->batches) {
      out << b.id << "\n";
    }
    return 0;
  }
  reports::Report report;
  reports::View view{{"id", "name", "label", "matches", "state"}, {}};
  report.data.keys = {"id", "name", "label", "matches_done", "matches_planned", "state"};
  for (const msg::BatchRow& b : list->batches) {
    view.rows.push_back({std::to_string(b.id), b.name, b.label.value_or("-"),
                         std::to_string(b.matches_done) + "/" + std::to_string(b.matches_planned),
                         b.State()});
    report.data.rows.push_back({b.id, b.name,
                                b.label ? nlohmann::json(*b.label) : nlohmann::json(nullptr),
                                b.matches_done, b.matches_planned, b.State()});
  }
  report.views.push_back(std::move(view));
  report.json_document = list->ToJson();  // the coordinator's rows whole
  out << reports::Render(report, *f);
  return 0;
}

int PrintStatus(client::CoordinatorApi& api, const std::string& batch, std::ostream& out,
                std::ostream& err) {
  if (batch.empty()) {
    return Batches(api, "", 20, "text", out, err);
  }
  Result<msg::BatchStatus> r = api.Batch(batch);
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  out << reports::ProgressLine(*r) << " [" << Printable(r->state) << "]\n";
  if (r->sequential) {
    out << reports::SequentialLine(*r->sequential) << "\n";
  }
  return 0;
}

int Watch(client::CoordinatorApi& api, int64_t batch, std::ostream& out, std::ostream& err) {
  const bool tty = ::isatty(STDOUT_FILENO) != 0 && &out == &std::cout;
  std::string last;
  auto last_print = std::chrono::steady_clock::now() - std::chrono::hours(1);
  msg::BatchStatus b;
  while (true) {
    Result<msg::BatchStatus> r = api.Batch(std::to_string(batch));
    if (!r.ok()) {
      return Fail(err, r.status());
    }
    b = std::move(*r);
    std::string line = reports::ProgressLine(b);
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
  Result<msg::BatchResults> res = api.Results(std::to_string(batch));
  if (!res.ok()) {
    return Fail(err, res.status());
  }
  int64_t completed = 0, total = 0, not_needed = 0;
  for (const msg::MatchRow& m : res->matches) {
    if (m.state == "not_needed") {
      ++not_needed;  // stopped by the sequential test before it was played
      continue;
    }
    ++total;
    completed += m.outcome == "completed" ? 1 : 0;
  }
  // Matches after training that were never queued (their model was not
  // trained, or the batch was cancelled first) have no row but count.
  total += b.matches.not_played;
  out << "batch " << batch << " " << Printable(b.state) << ": " << completed << " of " << total
      << " matches completed";
  if (not_needed > 0) {
    out << ", " << not_needed << " not needed (the sequential test had decided)";
  }
  out << "\n";
  out << reports::OutcomeSummary(*res);
  if (b.sequential) {
    out << reports::SequentialLine(*b.sequential) << "\n";
  }
  return completed == total ? 0 : 1;
}

namespace {

// POST /v1/batches/B/ACTION, whose reply counts the tasks it changed under `key`.
int ChangeBatch(client::CoordinatorApi& api, const std::string& batch, const std::string& action,
                const char* key, const std::string& done, std::ostream& out, std::ostream& err) {
  Result<msg::BatchChanged> c = api.ChangeBatch(batch, action, key);
  if (!c.ok()) {
    return Fail(err, c.status());
  }
  out << "batch " << batch << ": " << c->tasks << " " << done << "\n";
  return 0;
}

}  // namespace

int Ui(client::CoordinatorApi& api, const std::string& base_url, std::ostream& out,
       std::ostream& err) {
  Result<msg::UiCode> code = api.UiCode();
  if (!code.ok()) {
    return Fail(err, code.status());
  }
  out << Printable(base_url + client::routes::UiLogin(code->code)) << "\n";
  err << "Open it in a browser: it works once, within " << code->expires_in_seconds / 60
      << " minutes, and then opens a session of the dashboard.\n";
  return 0;
}

int Cancel(client::CoordinatorApi& api, const std::string& batch, std::ostream& out,
           std::ostream& err) {
  return ChangeBatch(api, batch, "cancel", "cancelled_tasks", "tasks cancelled", out, err);
}

int Retry(client::CoordinatorApi& api, const std::string& batch, std::ostream& out,
          std::ostream& err) {
  return ChangeBatch(api, batch, "retry", "requeued_tasks", "failed tasks queued again", out, err);
}

int Results(client::CoordinatorApi& api, const std::string& batch, const std::string& format,
            std::ostream& out, std::ostream& err, const std::string& log_root) {
  const Result<reports::Format> f = reports::ParseFormat(format);
  if (!f.ok()) {
    err << Printable(f.status().message()) << "\n";
    return 2;
  }
  Result<msg::BatchResults> r = api.Results(batch);
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  out << reports::Render(reports::ResultsReport(*r, log_root), *f);
  return 0;
}

int Datasets(client::CoordinatorApi& api, const std::string& team, const std::string& batch,
             const std::string& format, std::ostream& out, std::ostream& err) {
  const Result<reports::Format> f = reports::ParseFormat(format);
  if (!f.ok()) {
    err << Printable(f.status().message()) << "\n";
    return 2;
  }
  client::routes::DatasetQuery q;
  if (!team.empty()) {
    q.team = team;
  }
  if (!batch.empty()) {
    q.batch = batch;
  }
  Result<msg::DatasetList> r = api.Datasets(q);
  if (!r.ok()) {
    return Fail(err, r.status());
  }
  out << reports::Render(reports::DatasetsReport(*r), *f);
  return 0;
}

}  // namespace kickoff::cli
