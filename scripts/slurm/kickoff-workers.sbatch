#!/usr/bin/env bash
# kickoff-workers.sbatch: kickoff-worker on every node of a Slurm allocation,
# pulling matches from a kickoffd over the cluster network. kickoff does not
# schedule hosts itself: Slurm starts the workers, the workers lease tasks.
#
#   export KICKOFF_URL=http://login1:7700 KICKOFF_TOKEN_FILE=$HOME/.kickoff/token
#   sbatch --array=0-7 --cpus-per-task=8 scripts/slurm/kickoff-workers.sbatch   # 8 jobs, a worker each
#   sbatch --nodes=4 --exclusive scripts/slurm/kickoff-workers.sbatch           # one job, a worker per node
#
# Environment (sbatch passes the submitting shell's environment on):
#   KICKOFF_URL             the coordinator, http://HOST:PORT (required)
#   KICKOFF_TOKEN_FILE      a file with kickoffd's bearer token, readable on the nodes (required)
#   KICKOFF_WORKER          the kickoff-worker program (default: kickoff-worker on PATH)
#   KICKOFF_CPUS_PER_MATCH  CPUs one match gets (default 1): --slots is the node's
#                           allocated CPUs divided by it
#   KICKOFF_WORK_DIR        where run directories live, on the node's own disk
#                           (default: $TMPDIR, else /tmp)
#   KICKOFF_WORKER_ARGS     more kickoff-worker flags, e.g. "--ports 20000 --ports-end 30000"
#   KICKOFF_ARTIFACT_ROOT   the shared artifact root, the directory kickoffd runs with as
#                           --artifact-root (on the cluster's shared filesystem): logs and
#                           shards are written there instead of uploaded (default: none)
#
# scancel, preemption and the end of the time limit send SIGTERM, then
# SIGKILL after the cluster's KillWait: the worker runs with
# --release-on-term, so the first SIGTERM cancels its matches and gives their
# leases back at once, and a SIGKILL leaves leases that expire. Either way the
# matches run again on another worker; a result is only ever stored once.
#
#SBATCH --job-name=kickoff-workers
#SBATCH --ntasks-per-node=1
#SBATCH --output=kickoff-workers-%j.out
set -euo pipefail

run_worker() {
  set -euo pipefail
  local url=${KICKOFF_URL:-}
  local token=${KICKOFF_TOKEN_FILE:-}
  if [[ -z $url ]]; then
    echo "kickoff-workers: KICKOFF_URL is not set (the coordinator, http://HOST:PORT)" >&2
    exit 2
  fi
  if [[ -z $token || ! -r $token ]]; then
    echo "kickoff-workers: KICKOFF_TOKEN_FILE '${token}' is not a readable file on $(hostname)" >&2
    exit 2
  fi
  local worker=${KICKOFF_WORKER:-kickoff-worker}
  if ! command -v "$worker" >/dev/null; then
    echo "kickoff-workers: no kickoff-worker program '$worker' on $(hostname) (set KICKOFF_WORKER)" >&2
    exit 2
  fi
  local per_match=${KICKOFF_CPUS_PER_MATCH:-1}
  local cpus=${SLURM_CPUS_ON_NODE:-$(nproc)}
  if [[ -n ${SLURM_CPUS_PER_TASK:-} && ${SLURM_CPUS_PER_TASK} -lt $cpus ]]; then
    cpus=$SLURM_CPUS_PER_TASK  # several array tasks on one node: only this task's share
  fi
  if ! [[ $per_match =~ ^[1-9][0-9]*$ ]]; then
    echo "kickoff-workers: KICKOFF_CPUS_PER_MATCH '$per_match' is not a positive integer" >&2
    exit 2
  fi
  local slots=$((cpus / per_match))
  ((slots >= 1)) || slots=1
  local host
  host=$(hostname -s)
  local job=${SLURM_JOB_ID:-nojob}
  if [[ -n ${SLURM_ARRAY_JOB_ID:-} ]]; then
    job="${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"  # as squeue shows it
  fi
  local name="slurm-${job}-${host}"
  local work="${KICKOFF_WORK_DIR:-${TMPDIR:-/tmp}}/kickoff-work-${job}"
  mkdir -p "$work"
  local shared=()
  if [[ -n ${KICKOFF_ARTIFACT_ROOT:-} ]]; then
    shared=(--artifact-root "$KICKOFF_ARTIFACT_ROOT")
  fi
  echo "kickoff-workers: ${name}: ${slots} slots (${cpus} CPUs, ${per_match} per match), coordinator ${url}"
  # exec: the worker is the step's own process, so Slurm's SIGTERM reaches it
  # directly and the step ends when it has given its leases back.
  # shellcheck disable=SC2086  # KICKOFF_WORKER_ARGS is a list of flags
  exec "$worker" --coordinator "$url" --token-file "$token" --slots "$slots" --work-dir "$work" \
    --name "$name" --release-on-term "${shared[@]}" ${KICKOFF_WORKER_ARGS:-}
}

if [[ ${SLURM_JOB_NUM_NODES:-1} -gt 1 && -z ${SLURM_STEP_ID:-} ]]; then
  # Several nodes: one step task per node, each running its own worker. A
  # step without --exact gets all the job's CPUs on each of its nodes.
  export -f run_worker
  exec srun --ntasks-per-node=1 --kill-on-bad-exit=0 bash -c run_worker
fi
run_worker
