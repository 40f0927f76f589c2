// kickoff: the user's command line. Thin: parse flags, run a command, map its
// result to the exit code (0 ok, 1 the work failed, 2 bad input).
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/api_commands.h"
#include "cli/extract_command.h"
#include "cli/local_data.h"
#include "cli/report_command.h"
#include "cli/train_command.h"
#include "cli/validate_command.h"

int main(int argc, char** argv) {
  CLI::App app{"kickoff: RoboCup 2D experiments at scale"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "kickoff 0.1.0");

  kickoff::cli::ConnectFlags connect;
  auto add_connect = [&](CLI::App* cmd) {
    cmd->add_option("--coordinator", connect.url, "Coordinator URL (or KICKOFF_URL)");
    cmd->add_option("--token-file", connect.token_file, "Bearer token file (or KICKOFF_TOKEN_FILE)");
  };
  // Commands that only read also read a data directory in place, without a kickoffd.
  std::string read_data;
  auto add_read = [&](CLI::App* cmd) {
    add_connect(cmd);
    cmd->add_option("--data", read_data, "Read this data directory in place (read-only), not a coordinator");
  };

  kickoff::cli::ValidateOptions validate;
  CLI::App* cmd_validate =
      app.add_subcommand("validate", "Check matchup batches (and the team registry and server profile)");
  cmd_validate->add_option("files", validate.batches, "Matchup batch files")->required();
  cmd_validate->add_option("--teams", validate.teams, "Team registry to check team names against");
  cmd_validate->add_option("--server", validate.server, "Server profile (default: the batch's profile, looked up)");
  bool syntax_only = false;
  cmd_validate->add_flag("--syntax-only", syntax_only,
                         "Do not check that the server and teams can be started on this machine");

  kickoff::cli::SubmitFlags submit;
  bool wait = false;
  CLI::App* cmd_submit = app.add_subcommand("submit", "Queue a batch on a coordinator");
  cmd_submit->add_option("spec", submit.spec, "Matchup batch file")->required();
  cmd_submit->add_option("--teams", submit.teams, "Team registry")->required();
  cmd_submit->add_option("--server", submit.server, "Server profile (default: the batch's profile)");
  cmd_submit->add_option("--label", submit.label, "Label, e.g. nightly-{name} ({name}: the batch's name)");
  cmd_submit->add_flag("--wait", wait, "Watch the batch to its end");
  cmd_submit->add_flag("--strict", submit.strict,
                       "Refuse to submit when the server or a team cannot be started on this machine");
  add_connect(cmd_submit);

  std::string batches_label, batches_format = "text";
  int64_t batches_last = 20;
  CLI::App* cmd_batches = app.add_subcommand("batches", "List batches, newest first");
  cmd_batches->add_option("--label", batches_label, "Only batches with this label");
  cmd_batches->add_option("--last", batches_last, "At most this many (default 20, 0 = all)");
  cmd_batches->add_option("--format", batches_format, "text, json or ids");
  add_read(cmd_batches);

  std::string batch;
  CLI::App* cmd_status = app.add_subcommand("status", "List batches, or show one");
  cmd_status->add_option("batch", batch, "Batch id");
  add_read(cmd_status);
  int64_t watch_batch = 0;
  CLI::App* cmd_watch = app.add_subcommand("watch", "Follow a batch to its end");
  cmd_watch->add_option("batch", watch_batch, "Batch id")->required();
  add_connect(cmd_watch);
  CLI::App* cmd_cancel = app.add_subcommand("cancel", "Cancel a batch");
  cmd_cancel->add_option("batch", batch, "Batch id")->required();
  add_connect(cmd_cancel);
  CLI::App* cmd_retry = app.add_subcommand("retry", "Queue a batch's failed tasks again");
  cmd_retry->add_option("batch", batch, "Batch id")->required();
  add_connect(cmd_retry);
  std::string format = "text";
  CLI::App* cmd_results = app.add_subcommand("results", "One row per match of a batch");
  cmd_results->add_option("batch", batch, "Batch id")->required();
  cmd_results->add_option("--format", format, "text, csv, json or md");
  add_read(cmd_results);

  std::string ds_team, ds_batch, ds_format = "text";
  CLI::App* cmd_datasets = app.add_subcommand("datasets", "Samples per team and level in the coordinator's shards");
  cmd_datasets->add_option("--team", ds_team, "Only this team (registry name)");
  cmd_datasets->add_option("--batch", ds_batch, "Only this batch");
  cmd_datasets->add_option("--format", ds_format, "text or json");
  add_read(cmd_datasets);

  kickoff::cli::RunFlags run;
  CLI::App* cmd_run = app.add_subcommand("run", "Run a batch here: a private coordinator and local workers");
  cmd_run->add_option("spec", run.submit.spec, "Matchup batch file")->required();
  cmd_run->add_option("--teams", run.submit.teams, "Team registry")->required();
  cmd_run->add_option("--server", run.submit.server, "Server profile (default: the batch's profile)");
  cmd_run->add_option("--workers", run.workers, "Local slots (default: the number of cores)");
  cmd_run->add_option("--data", run.data, "Data directory (database, logs)");
  bool run_no_pin = false;
  cmd_run->add_flag("--no-pin-cpus", run_no_pin, "Let every match run on all CPUs (default: one share per slot)");
  bool run_no_sched_batch = false;
  cmd_run->add_flag("--no-sched-batch", run_no_sched_batch,
                    "Run synch-mode matches with the normal scheduling policy (default: SCHED_BATCH)");
  cmd_run->add_option("--team-leave-ms", run.team_leave_ms,
                      "How long the teams may take to leave by themselves after the server has exited "
                      "and its logs are closed; then they are stopped (ms)")
      ->check(CLI::Range(0, 600'000));

  kickoff::cli::ExtractFlags extract;
  CLI::App* cmd_extract = app.add_subcommand("extract", "Write pass-sample shards from game logs (offline)");
  cmd_extract->add_option("logs", extract.logs, "Game logs (.rcg or .rcg.gz)")->required();
  cmd_extract->add_option("--team", extract.teams, "Passing team, as named in the logs (repeatable)")->required();
  cmd_extract->add_option("--level", extract.level, "low, mid, high or all (default all)");
  cmd_extract->add_option("--out", extract.out, "Output directory")->required();
  cmd_extract->add_flag("--gzip", extract.gzip, "Write .csv.gz shards");
  cmd_extract->add_flag("--strict", extract.strict, "Any damaged log line is an error");
  cmd_extract->add_flag("--force", extract.force, "Replace shards that exist already");

  CLI::App* cmd_report = app.add_subcommand("report", "Comparison tables");
  cmd_report->require_subcommand(1);
  std::vector<std::string> report_batches;
  std::string report_team, report_format = "text";
  CLI::App* cmd_table2 = cmd_report->add_subcommand("table2", "Receiver prediction accuracy per team and level");
  cmd_table2->add_option("--batch", report_batches, "Only models trained by these batches (repeatable)");
  cmd_table2->add_option("--team", report_team, "Only this team");
  cmd_table2->add_option("--format", report_format, "text, md, csv or json");
  add_read(cmd_table2);

  kickoff::cli::Table3Flags table3;
  CLI::App* cmd_table3 = cmd_report->add_subcommand("table3", "Candidate against baseline per opponent, with statistics");
  cmd_table3->add_option("--batch", table3.batches, "Batch (repeatable: results are pooled)")->required();
  cmd_table3->add_option("--baseline", table3.baseline, "Baseline team (default: the batch's report section)");
  cmd_table3->add_option("--candidate", table3.candidate, "Candidate team (default: the batch's report section)");
  cmd_table3->add_option("--format", table3.format, "text, md, csv or json");
  add_read(cmd_table3);
  kickoff::cli::CompareFlags compare;
  CLI::App* cmd_compare = cmd_report->add_subcommand("compare", "A batch against an earlier one: exit 3 on a regression");
  cmd_compare->add_option("--batch", compare.batch, "The new batch")->required();
  cmd_compare->add_option("--against", compare.against, "The old batch")->required();
  cmd_compare->add_option("--alpha", compare.alpha, "Significance level (default 0.05)");
  cmd_compare->add_option("--format", compare.format, "text, md or json");
  add_read(cmd_compare);

  kickoff::cli::TrainFlags train;
  CLI::App* cmd_train = app.add_subcommand("train", "Train the receiver-prediction network on shards (offline)");
  cmd_train->add_option("--team", train.team, "Passing team, as in the shard names")->required();
  cmd_train->add_option("--level", train.level, "low, mid, high or all (default all)");
  cmd_train->add_option("--data", train.data, "Directory of shards")->required();
  cmd_train->add_option("--out", train.out, "Directory for the models and metrics")->required();
  cmd_train->add_option("--hidden", train.hidden, "Hidden layer sizes (default 256,64)")->delimiter(',');
  cmd_train->add_option("--epochs", train.epochs, "Most epochs (default 60)");
  cmd_train->add_option("--batch", train.batch, "Mini-batch size (default 128)");
  cmd_train->add_option("--patience", train.patience, "Epochs without a better validation top-1 (default 10)");
  cmd_train->add_option("--learning-rate", train.learning_rate, "Adam step size (default 0.001)");
  cmd_train->add_option("--seed", train.seed, "Seed of the split, sampling and weights (default 1)");
  cmd_train->add_option("--max-samples", train.max_samples, "Cap on the samples used (default 50000)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (*cmd_validate) {
    validate.local_checks = !syntax_only;
    return kickoff::cli::RunValidate(validate, std::cout, std::cerr);
  }
  if (*cmd_extract) {
    return kickoff::cli::RunExtract(extract, std::cout, std::cerr);
  }
  if (*cmd_train) {
    return kickoff::cli::RunTrain(train, std::cout, std::cerr);
  }
  if (*cmd_run) {
    run.pin_cpus = !run_no_pin;
    run.batch_scheduling = !run_no_sched_batch;
    return kickoff::cli::Run(run, std::cout, std::cerr);
  }
  std::unique_ptr<kickoff::cli::LocalData> local;
  if (!read_data.empty()) {
    if (!connect.url.empty()) {
      std::cerr << "kickoff: give --coordinator or --data, not both\n";
      return 2;
    }
    auto opened = kickoff::cli::LocalData::Open(read_data);
    if (!opened.ok()) {
      std::cerr << "kickoff: --data " << read_data << ": " << opened.status().message() << "\n";
      return 2;
    }
    local = std::move(opened).value();
  }
  auto endpoint = local ? kickoff::Result<kickoff::client::Endpoint>(local->endpoint())
                        : kickoff::cli::ResolveEndpoint(connect);
  if (!endpoint.ok()) {
    std::cerr << "kickoff: " << endpoint.status().message() << "\n";
    return 2;
  }
  kickoff::client::ApiClient api(*endpoint);
  if (*cmd_submit) {
    return kickoff::cli::Submit(api, submit, wait, std::cout, std::cerr);
  }
  if (*cmd_batches) {
    return kickoff::cli::Batches(api, batches_label, batches_last, batches_format, std::cout, std::cerr);
  }
  if (*cmd_status) {
    return kickoff::cli::Status(api, batch, std::cout, std::cerr);
  }
  if (*cmd_watch) {
    return kickoff::cli::Watch(api, watch_batch, std::cout, std::cerr);
  }
  if (*cmd_cancel) {
    return kickoff::cli::Cancel(api, batch, std::cout, std::cerr);
  }
  if (*cmd_retry) {
    return kickoff::cli::Retry(api, batch, std::cout, std::cerr);
  }
  if (*cmd_datasets) {
    return kickoff::cli::Datasets(api, ds_team, ds_batch, ds_format, std::cout, std::cerr);
  }
  if (*cmd_table3) {
    return kickoff::cli::ReportTable3(api, table3, std::cout, std::cerr);
  }
  if (*cmd_compare) {
    return kickoff::cli::ReportCompare(api, compare, std::cout, std::cerr);
  }
  if (*cmd_table2) {
    return kickoff::cli::ReportTable2(api, report_batches, report_team, report_format, std::cout, std::cerr);
  }
  if (*cmd_results) {
    return kickoff::cli::Results(api, batch, format, std::cout, std::cerr, read_data);
  }
  return 2;
}
