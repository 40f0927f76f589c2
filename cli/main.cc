// kickoff: the user's command line. Thin: parse flags, run a command, map its
// result to the exit code (cli/exit_code.h: 0 ok, 1 the work failed, 2 bad
// input). Each command is its flags and a function: one that runs here, or
// one that talks to a coordinator (or reads a data directory in place).
#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <memory>
#include <vector>

#include "cli/api_commands.h"
#include "cli/extract_command.h"
#include "cli/local_data.h"
#include "cli/run_command.h"
#include "cli/train_command.h"
#include "cli/validate_command.h"
#include "core/exit_code.h"
#include "core/printable.h"
#include "reports/null_report.h"
#include "reports/report_command.h"
#include "reports/sprt_report.h"

namespace {

namespace cli = kickoff::cli;
namespace reports = kickoff::reports;
using kickoff::client::CoordinatorApi;

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> here = nullptr;                   // runs without a coordinator
  std::function<int(CoordinatorApi&)> remote = nullptr;  // with one
};

// Where the commands that talk to a coordinator find it.
struct Connection {
  cli::ConnectFlags flags;
  std::string read_data;  // --data: a data directory read in place instead

  void AddTo(CLI::App* cmd) {
    cmd->add_option("--coordinator", flags.url, "Coordinator URL (or KICKOFF_URL)");
    cmd->add_option("--token-file", flags.token_file, "Bearer token file (or KICKOFF_TOKEN_FILE)");
  }
  // Commands that only read also read a data directory in place.
  void AddReadTo(CLI::App* cmd) {
    AddTo(cmd);
    cmd->add_option("--data", read_data,
                    "Read this data directory in place (read-only), not a coordinator");
  }
  int Run(const std::function<int(CoordinatorApi&)>& command) const;
};

int Connection::Run(const std::function<int(CoordinatorApi&)>& command) const {
  std::unique_ptr<cli::LocalData> local;
  if (!read_data.empty()) {
    if (!flags.url.empty()) {
      std::cerr << "kickoff: give --coordinator or --data, not both\n";
      return kickoff::kExitBadInput;
    }
    auto opened = cli::LocalData::Open(read_data);
    if (!opened.ok()) {
      std::cerr << "kickoff: --data " << kickoff::Printable(read_data) << ": "
                << kickoff::PrintableLines(opened.status().message()) << "\n";
      return kickoff::kExitBadInput;
    }
    local = std::move(opened).value();
  }
  auto endpoint = local ? kickoff::Result<kickoff::client::Endpoint>(local->endpoint())
                        : cli::ResolveEndpoint(flags);
  if (!endpoint.ok()) {
    std::cerr << "kickoff: " << kickoff::PrintableLines(endpoint.status().message()) << "\n";
    return kickoff::kExitBadInput;
  }
  kickoff::client::HttpCoordinator api(*endpoint);
  return command(api);
}

void AddOffline(CLI::App& app, std::vector<Command>& cmds) {
  auto validate = std::make_shared<cli::ValidateOptions>();
  auto syntax_only = std::make_shared<bool>(false);
  CLI::App* v = app.add_subcommand(
      "validate", "Check matchup batches (and the team registry and server profile)");
  v->add_option("files", validate->batches, "Matchup batch files")->required();
  v->add_option("--teams", validate->teams, "Team registry to check team names against");
  v->add_option("--server", validate->server,
                "Server profile (default: the batch's profile, looked up)");
  v->add_flag("--syntax-only", *syntax_only,
              "Do not check that the server and teams can be started on this machine");
  cmds.push_back({v, [=] {
                    validate->local_checks = !*syntax_only;
                    return cli::RunValidate(*validate, std::cout, std::cerr);
                  }});

  auto extract = std::make_shared<cli::ExtractFlags>();
  CLI::App* e = app.add_subcommand("extract", "Write pass-sample shards from game logs (offline)");
  e->add_option("logs", extract->logs, "Game logs (.rcg or .rcg.gz)")->required();
  e->add_option("--team", extract->teams, "Passing team, as named in the logs (repeatable)")
      ->required();
  e->add_option("--level", extract->level, "low, mid, high or all (default all)");
  e->add_option("--sampling", extract->sampling,
                "pass (the passer's last kick), possession (every cycle a team holds the "
                "ball) or all (default pass)");
  e->add_option("--out", extract->out, "Output directory")->required();
  e->add_flag("--gzip", extract->gzip, "Write .csv.gz shards");
  e->add_flag("--strict", extract->strict, "Any damaged log line is an error");
  e->add_flag("--force", extract->force, "Replace shards that exist already");
  cmds.push_back({e, [=] { return cli::RunExtract(*extract, std::cout, std::cerr); }});

  auto train = std::make_shared<cli::TrainFlags>();
  CLI::App* t =
      app.add_subcommand("train", "Train the receiver-prediction network on shards (offline)");
  t->add_option("--team", train->team, "Passing team, as in the shard names")->required();
  t->add_option("--level", train->level, "low, mid, high or all (default all)");
  t->add_option("--sampling", train->sampling,
                "The shards' sampling: pass or possession "
                "(default pass)");
  t->add_option("--data", train->data, "Directory of shards")->required();
  t->add_option("--out", train->out, "Directory for the models and metrics")->required();
  t->add_option("--hidden", train->hidden, "Hidden layer sizes (default 256,64)")->delimiter(',');
  t->add_option("--epochs", train->epochs, "Most epochs (default 60)");
  t->add_option("--batch", train->batch, "Mini-batch size (default 128)");
  t->add_option("--patience", train->patience,
                "Epochs without a better validation top-1 (default 10)");
  t->add_option("--learning-rate", train->learning_rate, "Adam step size (default 0.001)");
  t->add_option("--seed", train->seed, "Seed of the split, sampling and weights (default 1)");
  t->add_option("--max-samples", train->max_samples, "Cap on the samples used (default 50000)");
  cmds.push_back({t, [=] { return cli::RunTrain(*train, std::cout, std::cerr); }});
}

void AddRun(CLI::App& app, std::vector<Command>& cmds) {
  auto run = std::make_shared<cli::RunFlags>();
  auto no_pin = std::make_shared<bool>(false);
  auto no_sched_batch = std::make_shared<bool>(false);
  CLI::App* r =
      app.add_subcommand("run", "Run a batch here: a private coordinator and local workers");
  r->add_option("spec", run->submit.spec, "Matchup batch file")->required();
  r->add_option("--teams", run->submit.teams, "Team registry")->required();
  r->add_option("--server", run->submit.server, "Server profile (default: the batch's profile)");
  r->add_option("--workers", run->workers, "Local slots (default: the number of cores)");
  r->add_option("--data", run->data, "Data directory (database, logs)");
  r->add_flag("--no-pin-cpus", *no_pin,
              "Let every match run on all CPUs (default: one share per slot)");
  r->add_flag("--no-sched-batch", *no_sched_batch,
              "Run synch-mode matches with the normal scheduling policy (default: SCHED_BATCH)");
  r->add_option("--team-leave-ms", run->team_leave_ms,
                "How long the teams may take to leave by themselves after the server has exited "
                "and its logs are closed; then they are stopped (ms)")
      ->check(CLI::Range(0, 600'000));
  cmds.push_back({r, [=] {
                    run->pin_cpus = !*no_pin;
                    run->batch_scheduling = !*no_sched_batch;
                    return cli::Run(*run, std::cout, std::cerr);
                  }});
}

void AddBatchCommands(CLI::App& app, Connection& conn, std::vector<Command>& cmds) {
  auto submit = std::make_shared<cli::SubmitFlags>();
  auto wait = std::make_shared<bool>(false);
  CLI::App* s = app.add_subcommand("submit", "Queue a batch on a coordinator");
  s->add_option("spec", submit->spec, "Matchup batch file")->required();
  s->add_option("--teams", submit->teams, "Team registry")->required();
  s->add_option("--server", submit->server, "Server profile (default: the batch's profile)");
  s->add_option("--label", submit->label, "Label, e.g. nightly-{name} ({name}: the batch's name)");
  s->add_flag("--wait", *wait, "Watch the batch to its end");
  s->add_flag("--strict", submit->strict,
              "Refuse to submit when the server or a team cannot be started on this machine");
  conn.AddTo(s);
  cmds.push_back({s, nullptr, [=](CoordinatorApi& api) {
                    return cli::Submit(api, *submit, *wait, std::cout, std::cerr);
                  }});

  auto label = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("text");
  auto last = std::make_shared<int64_t>(20);
  CLI::App* b = app.add_subcommand("batches", "List batches, newest first");
  b->add_option("--label", *label, "Only batches with this label");
  b->add_option("--last", *last, "At most this many (default 20, 0 = all)");
  b->add_option("--format", *format, "text, md, csv, json or ids");
  conn.AddReadTo(b);
  cmds.push_back({b, nullptr, [=](CoordinatorApi& api) {
                    return cli::Batches(api, *label, *last, *format, std::cout, std::cerr);
                  }});

  // One batch: status, watch, cancel, retry.
  auto batch = std::make_shared<std::string>();
  auto watch_batch = std::make_shared<int64_t>(0);
  CLI::App* st = app.add_subcommand("status", "List batches, or show one");
  st->add_option("batch", *batch, "Batch id");
  conn.AddReadTo(st);
  cmds.push_back({st, nullptr, [=](CoordinatorApi& api) {
                    return cli::PrintStatus(api, *batch, std::cout, std::cerr);
                  }});
  CLI::App* w = app.add_subcommand("watch", "Follow a batch to its end");
  w->add_option("batch", *watch_batch, "Batch id")->required();
  conn.AddTo(w);
  cmds.push_back({w, nullptr, [=](CoordinatorApi& api) {
                    return cli::Watch(api, *watch_batch, std::cout, std::cerr);
                  }});
  CLI::App* ui =
      app.add_subcommand("ui", "Print a one-time login address of kickoffd's web dashboard (/ui/)");
  conn.AddTo(ui);
  cmds.push_back({ui, nullptr, [&conn](CoordinatorApi& api) {
                    auto endpoint = cli::ResolveEndpoint(conn.flags);
                    return cli::Ui(api, endpoint.ok() ? endpoint->ToString() : "", std::cout,
                                   std::cerr);
                  }});
  for (auto [name, help, action] :
       {std::tuple{"cancel", "Cancel a batch", &cli::Cancel},
        std::tuple{"retry", "Queue a batch's failed tasks again", &cli::Retry}}) {
    CLI::App* c = app.add_subcommand(name, help);
    c->add_option("batch", *batch, "Batch id")->required();
    conn.AddTo(c);
    cmds.push_back({c, nullptr, [=, act = action](CoordinatorApi& api) {
                      return act(api, *batch, std::cout, std::cerr);
                    }});
  }
}

void AddResultCommands(CLI::App& app, Connection& conn, std::vector<Command>& cmds) {
  auto batch = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("text");
  CLI::App* r = app.add_subcommand("results", "One row per match of a batch");
  r->add_option("batch", *batch, "Batch id")->required();
  r->add_option("--format", *format, "text, md, csv or json");
  conn.AddReadTo(r);
  cmds.push_back({r, nullptr, [=, &conn](CoordinatorApi& api) {
                    return cli::Results(api, *batch, *format, std::cout, std::cerr, conn.read_data);
                  }});

  auto team = std::make_shared<std::string>();
  auto ds_batch = std::make_shared<std::string>();
  auto ds_format = std::make_shared<std::string>("text");
  CLI::App* d =
      app.add_subcommand("datasets", "Samples per team and level in the coordinator's shards");
  d->add_option("--team", *team, "Only this team (registry name)");
  d->add_option("--batch", *ds_batch, "Only this batch");
  d->add_option("--format", *ds_format, "text, md, csv or json");
  conn.AddReadTo(d);
  cmds.push_back({d, nullptr, [=](CoordinatorApi& api) {
                    return cli::Datasets(api, *team, *ds_batch, *ds_format, std::cout, std::cerr);
                  }});
}

void AddReports(CLI::App& app, Connection& conn, std::vector<Command>& cmds) {
  CLI::App* report = app.add_subcommand("report", "Comparison tables");
  report->require_subcommand(1);
  auto batches = std::make_shared<std::vector<std::string>>();
  auto team = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("text");
  CLI::App* t2 =
      report->add_subcommand("table2", "Receiver prediction accuracy per team and level");
  t2->add_option("--batch", *batches, "Only models trained by these batches (repeatable)");
  t2->add_option("--team", *team, "Only this team");
  t2->add_option("--format", *format, "text, md, csv or json");
  conn.AddReadTo(t2);
  cmds.push_back({t2, nullptr, [=](CoordinatorApi& api) {
                    return reports::ReportTable2(api, *batches, *team, *format, std::cout,
                                                 std::cerr);
                  }});

  auto table3 = std::make_shared<reports::Table3Flags>();
  CLI::App* t3 =
      report->add_subcommand("table3", "Candidate against baseline per opponent, with statistics");
  t3->add_option("--batch", table3->batches, "Batch (repeatable: results are pooled)")->required();
  t3->add_option("--baseline", table3->baseline,
                 "Baseline team (default: the batch's report section)");
  t3->add_option("--candidate", table3->candidate,
                 "Candidate team (default: the batch's report section)");
  t3->add_option("--format", table3->format, "text, md, csv or json");
  conn.AddReadTo(t3);
  cmds.push_back({t3, nullptr, [=](CoordinatorApi& api) {
                    return reports::ReportTable3(api, *table3, std::cout, std::cerr);
                  }});

  auto sprt_batch = std::make_shared<std::string>();
  auto sprt_format = std::make_shared<std::string>("text");
  CLI::App* sp = report->add_subcommand(
      "sprt", "A batch's sequential test: exit 0 H1 accepted, 3 H0 accepted, 4 no decision");
  sp->add_option("batch", *sprt_batch, "Batch id")->required();
  sp->add_option("--format", *sprt_format, "text, md, csv or json");
  conn.AddReadTo(sp);
  cmds.push_back({sp, nullptr, [=](CoordinatorApi& api) {
                    return reports::ReportSprt(api, *sprt_batch, *sprt_format, std::cout,
                                               std::cerr);
                  }});

  auto null_batch = std::make_shared<std::string>();
  auto null_format = std::make_shared<std::string>("text");
  CLI::App* nt = report->add_subcommand(
      "null", "A null test (a team against itself): exit 0 no bias, 5 biased, 4 no verdict");
  nt->add_option("batch", *null_batch, "Batch id")->required();
  nt->add_option("--format", *null_format, "text, md, csv or json");
  conn.AddReadTo(nt);
  cmds.push_back({nt, nullptr, [=](CoordinatorApi& api) {
                    return reports::ReportNull(api, *null_batch, *null_format, std::cout,
                                               std::cerr);
                  }});

  auto compare = std::make_shared<reports::CompareFlags>();
  CLI::App* c =
      report->add_subcommand("compare", "A batch against an earlier one: exit 3 on a regression");
  c->add_option("--batch", compare->batch, "The new batch")->required();
  c->add_option("--against", compare->against, "The old batch")->required();
  c->add_option("--alpha", compare->alpha, "Significance level (default 0.05)");
  c->add_option("--format", compare->format, "text, md, csv or json");
  conn.AddReadTo(c);
  cmds.push_back({c, nullptr, [=](CoordinatorApi& api) {
                    return reports::ReportCompare(api, *compare, std::cout, std::cerr);
                  }});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kickoff: RoboCup 2D experiments at scale"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "kickoff 0.1.0");
  Connection conn;
  std::vector<Command> cmds;
  AddOffline(app, cmds);
  AddRun(app, cmds);
  AddBatchCommands(app, conn, cmds);
  AddResultCommands(app, conn, cmds);
  AddReports(app, conn, cmds);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kickoff::kExitOk : kickoff::kExitBadInput;
  }
  for (const Command& c : cmds) {
    if (*c.app) {
      return c.here ? c.here() : conn.Run(c.remote);
    }
  }
  return kickoff::kExitBadInput;
}
