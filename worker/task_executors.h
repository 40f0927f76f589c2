// The executors of the three task kinds: each reads its payload with the
// strict reader, runs the task in task.run_dir, delivers its artifacts and
// its completion (delivery.h), and returns; a payload that does not read is
// the task's failure, with why. They run on the task's own thread.
//
//   match    the match (MatchRunner), its logs sent in parts while it runs,
//            then the result and the artifacts; models downloaded first
//   extract  the match's game log downloaded, read into dataset shards
//   train    the batch's shards of one team and level, trained into a model
#ifndef KICKOFF_WORKER_TASK_EXECUTORS_H_
#define KICKOFF_WORKER_TASK_EXECUTORS_H_

#include <nlohmann/json.hpp>

#include "core/task_payloads.h"
#include "trainer/train_job.h"
#include "worker/match_runner.h"
#include "worker/task_env.h"

namespace kickoff::worker {

void RunMatchTask(const TaskEnv& env, RunningTask& task, const nlohmann::json& payload);
void RunExtractTask(const TaskEnv& env, RunningTask& task, const nlohmann::json& payload);
void RunTrainTask(const TaskEnv& env, RunningTask& task, const nlohmann::json& payload);

// A match task's job, from its payload (see follow_ups.h); the models'
// files are set once they are downloaded.
MatchJob MatchJobOf(const msg::MatchPayload& payload, const std::string& run_dir);

// A train task's job, from its payload: team, level, network shape, epochs,
// seed, sample cap; no shards or paths yet.
trainer::TrainJob TrainJobOf(const msg::TrainPayload& payload);

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_TASK_EXECUTORS_H_
