// PortAllocator: port blocks (server, coach, online coach: three consecutive
// UDP ports) for matches, never shared by two live matches on one host.
//
// A block is reserved by taking an exclusive flock on
// LOCK_DIR/kickoff-udp-<base>.lock (shared by every worker of the host), then
// binding its three ports to prove they are free. The probe sockets are
// closed by Release-of-probes just before the server starts; the lock is held
// until the match ends, so no other worker can take the block in between.
// Thread-safe.
#ifndef KICKOFF_WORKER_PORT_ALLOCATOR_H_
#define KICKOFF_WORKER_PORT_ALLOCATOR_H_

#include <array>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "core/status.h"

namespace kickoff::worker {

class PortBlock {
 public:
  PortBlock(int base, int lock_fd, std::array<int, 3> probes);
  ~PortBlock();  // releases the lock (and any probe still open)
  PortBlock(const PortBlock&) = delete;
  PortBlock& operator=(const PortBlock&) = delete;

  int server() const { return base_; }
  int coach() const { return base_ + 1; }
  int olcoach() const { return base_ + 2; }
  // Closes the probe sockets so the server can bind the ports.
  void ReleaseProbes();

 private:
  int base_;
  int lock_fd_;
  std::array<int, 3> probes_;
};

// The default range of port blocks: below Linux's ephemeral ports
// (32768-60999), so that the clients' own sockets rarely take a block's port.
inline constexpr int kDefaultFirstPort = 16000;
inline constexpr int kDefaultEndPort = 32000;

class PortAllocator {
 public:
  // Blocks are base, base+3, ... below end.
  PortAllocator(int first, int end, std::string lock_dir);

  // The next free block after the last one handed out; ResourceExhausted when
  // none is free. `avoid` lists bases not to use (a server said they were taken).
  Result<std::unique_ptr<PortBlock>> Acquire(const std::set<int>& avoid = {});

  static std::string DefaultLockDir();

 private:
  std::mutex mu_;
  int first_;
  int end_;
  int next_;
  std::string lock_dir_;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_PORT_ALLOCATOR_H_
