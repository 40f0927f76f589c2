// `kickoff run`: a batch run here, on a private coordinator and local
// workers, with the same Daemon (orchestrator/daemon.h) as kickoffd and the
// same WorkerHost (worker/worker_host.h) as kickoff-worker; progress while it
// runs, then the batch's report (Table 3, Table 2, the per-pairing summary)
// and its datasets. Exit 0 when every match completed.
#ifndef KICKOFF_CLI_RUN_COMMAND_H_
#define KICKOFF_CLI_RUN_COMMAND_H_

#include <ostream>
#include <string>

#include "cli/api_commands.h"

namespace kickoff::cli {

struct RunFlags {
  SubmitFlags submit;
  int workers = 0;               // 0: the number of cores
  bool pin_cpus = true;          // each local slot on its own share of the CPUs
  bool batch_scheduling = true;  // synch-mode matches under SCHED_BATCH
  int team_leave_ms = 0;         // teams leaving by themselves after the server, then stopped
  std::string data = "./kickoff-data";
};
int Run(const RunFlags& flags, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_RUN_COMMAND_H_
