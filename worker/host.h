// What a worker knows of the machine it runs on: its name, the free space
// of its work directory, the CPUs it may use and each slot's share of them.
#ifndef KICKOFF_WORKER_HOST_H_
#define KICKOFF_WORKER_HOST_H_

#include <cstdint>
#include <string>
#include <vector>

namespace kickoff::worker {

// This machine's host name ("" when unknown).
std::string HostName();
// Bytes free to unprivileged users in dir's filesystem; -1 when unknown.
int64_t FreeBytes(const std::string& dir);

// The CPUs of slot `slot` of `slots`: an equal, contiguous share of
// `allowed`; empty (no pinning) when there are fewer CPUs than slots or one slot.
std::vector<int> SlotCpus(const std::vector<int>& allowed, int slots, int slot);
// The CPUs this process may run on.
std::vector<int> AllowedCpus();

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_HOST_H_
