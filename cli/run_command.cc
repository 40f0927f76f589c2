#include "cli/run_command.h"

#include <unistd.h>

#include <algorithm>
#include <thread>

#include "client/routes.h"
#include "core/exit_code.h"
#include "core/printable.h"
#include "orchestrator/daemon.h"
#include "orchestrator/report_source.h"
#include "reports/null_report.h"
#include "reports/report_command.h"
#include "worker/worker_host.h"

namespace kickoff::cli {
namespace {

int Fail(std::ostream& err, const Status& s) {
  err << "kickoff run: " << PrintableLines(s.message()) << "\n";
  return ExitCodeFor(s);
}

// The report the batch asks for, then its datasets. A null test's verdict
// is the exit code (cli/null_report.h), else 0.
int PrintReports(client::CoordinatorApi& api, const BatchSpec& spec, int64_t id, std::ostream& out,
                 std::ostream& err) {
  const std::string batch = std::to_string(id);
  int verdict = kExitOk;
  if (spec.null_test) {
    out << "\n";
    verdict = reports::ReportNull(api, batch, "text", out, err);
  } else if (spec.report.kind == ReportKind::kTable3) {
    reports::Table3Flags t3;
    t3.batches = {batch};
    out << "\n";
    reports::ReportTable3(api, t3, out, err);
  } else if (auto res = api.Results(batch); res.ok()) {
    out << "\n" << reports::SummaryTable(*res);
  }
  if (spec.report.kind == ReportKind::kTable2) {
    out << "\n";
    reports::ReportTable2(api, {batch}, "", "text", out, err);
  }
  if (spec.extract) {
    auto ds = api.Datasets({std::nullopt, batch, false});
    if (ds.ok()) {
      out << "\ndatasets of batch " << id << ":\n"
          << reports::Render(reports::DatasetsReport(*ds), reports::Format::kText);
    }
  }
  return verdict;
}

worker::WorkerOptions LocalSlots(const RunFlags& flags) {
  worker::WorkerOptions o;
  o.name = "local-" + std::to_string(::getpid());
  o.pin_cpus = flags.pin_cpus;
  o.runner.batch_scheduling = flags.batch_scheduling;
  o.runner.leave_grace = std::chrono::milliseconds(flags.team_leave_ms);
  o.slots = flags.workers > 0 ? flags.workers
                              : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  o.work_dir = flags.data + "/work";
  return o;
}

}  // namespace

int Run(const RunFlags& flags, std::ostream& out, std::ostream& err) {
  std::vector<std::string> problems;
  BatchSpec spec;
  auto body = BuildSubmitBody(flags.submit, &problems, &spec);
  if (!body.ok()) {
    err << PrintableLines(body.status().message()) << "\n";
    return kExitBadInput;
  }
  for (const std::string& p : problems) {
    err << PrintableLines(p) << "\n";
  }
  if (!problems.empty()) {
    err << "kickoff run: the batch cannot start here; nothing was run\n";
    return kExitBadInput;
  }
  // The reaper forks: before any thread of this process exists.
  auto host = worker::WorkerHost::Start();
  if (!host.ok()) {
    return Fail(err, host.status());
  }
  orchestrator::DaemonOptions dopts;
  dopts.reporter = orchestrator::ReportBatch;  // the dashboard of the embedded coordinator
  dopts.data_dir = flags.data;
  dopts.coordinator.lease_ms = 30'000;
  auto daemon = orchestrator::Daemon::Start(dopts);
  if (!daemon.ok()) {
    // Another coordinator's directory is bad input here, as for kickoffd.
    Fail(err, daemon.status());
    return daemon.status().code() == StatusCode::kFailedPrecondition ? kExitBadInput
                                                                     : ExitCodeFor(daemon.status());
  }
  (*daemon)->RunInBackground();
  client::Endpoint ep;
  ep.host = "127.0.0.1";
  ep.port = (*daemon)->port();
  ep.token = (*daemon)->token();
  const worker::WorkerOptions slots = LocalSlots(flags);
  std::unique_ptr<worker::Worker> worker = (*host)->MakeWorker(ep, slots);
  std::thread worker_thread([&] { worker->Run(); });
  int rc = kExitFailed;
  {
    client::HttpCoordinator api(ep);
    Result<msg::Submitted> r = api.Submit(*body);
    if (!r.ok()) {
      rc = Fail(err, r.status());
    } else {
      out << "batch " << r->id << " (" << Printable(r->name) << "): " << r->matches
          << " matches on " << slots.slots << " local slots; data in " << flags.data << std::endl;
      rc = Watch(api, r->id, out, err);
      const int verdict = PrintReports(api, spec, r->id, out, err);
      rc = rc == kExitOk ? verdict : rc;  // matches that did not complete come first
    }
  }
  worker->Stop();
  worker->Stop();
  worker_thread.join();
  return rc;  // the daemon stops with its end
}

}  // namespace kickoff::cli
