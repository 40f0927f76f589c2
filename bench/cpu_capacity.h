// How much computing the machine's CPUs give, for reading a scaling figure.
// On a virtual machine a vCPU can be a hyperthread whose sibling the host
// gives to another guest, or a share of a core; the guest sees neither as busy
// nor as steal time, and it comes and goes within minutes. Here (2 vCPUs)
// one of them at a time has been seen running the probe below at half speed,
// alone or with the other busy, for minutes, then at full speed again.
//
// The probe is a dependent chain through memory (a stack slot read, added to
// and written back each step). A register-only multiply chain did not show
// the slow spells; this one did.
//
// MeasureCpuCapacity runs the probe on each allowed CPU alone, then on all at
// once, each on a thread bound to its CPU and timed in that thread's CPU
// time. Run it on an otherwise idle machine: a probe sharing its CPU with
// other work reads slower than the CPU is.
#ifndef KICKOFF_BENCH_CPU_CAPACITY_H_
#define KICKOFF_BENCH_CPU_CAPACITY_H_

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace kickoff::bench {

inline std::vector<int> AllowedCpuList() {
  std::vector<int> cpus;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
    return cpus;
  }
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &allowed)) {
      cpus.push_back(c);
    }
  }
  return cpus;
}

inline bool BindThisThread(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

inline double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) / 1e9;
}

// Nanoseconds of this thread's CPU time per step of the probe.
inline double ProbeNsPerStep(uint64_t steps) {
  const double t0 = ThreadCpuSeconds();
  volatile uint64_t acc = 0;
  for (uint64_t i = 0; i < steps; ++i) {
    acc = acc + i * i;
  }
  return (ThreadCpuSeconds() - t0) * 1e9 / static_cast<double>(steps);
}

struct CpuCapacity {
  std::vector<int> cpus;            // empty when a thread could not be bound
  std::vector<double> alone_ns;     // per CPU, ns a step with nothing else of ours running
  std::vector<double> together_ns;  // per CPU, with every CPU running the probe
  double fastest_ns() const { return *std::min_element(alone_ns.begin(), alone_ns.end()); }
  // Cores' worth of the fastest CPU alone that all CPUs give together (2.0
  // for two full cores; no CPU counts for more than one).
  double cores() const {
    double sum = 0;
    for (double ns : together_ns) {
      sum += std::min(1.0, fastest_ns() / ns);
    }
    return sum;
  }
  // The slowest CPU alone, as a share of the fastest alone.
  double slowest_alone_share() const {
    return fastest_ns() / *std::max_element(alone_ns.begin(), alone_ns.end());
  }
};

// About 0.1 s a probe, three probes' time in all on two CPUs.
inline CpuCapacity MeasureCpuCapacity(uint64_t steps = 200'000'000) {
  CpuCapacity out;
  out.cpus = AllowedCpuList();
  const size_t n = out.cpus.size();
  out.alone_ns.assign(n, -1);
  out.together_ns.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    std::thread([&, i] {
      if (BindThisThread(out.cpus[i])) {
        out.alone_ns[i] = ProbeNsPerStep(steps);
      }
    }).join();
  }
  std::atomic<int> waiting(static_cast<int>(n));
  std::vector<std::thread> threads;
  for (size_t i = 0; i < n; ++i) {
    threads.emplace_back([&, i] {
      const bool bound = BindThisThread(out.cpus[i]);
      waiting.fetch_sub(1);  // start together (also when this one failed, so the others start)
      while (waiting.load() > 0) {
      }
      if (bound) {
        out.together_ns[i] = ProbeNsPerStep(steps);
      }
    });
  }
  for (std::thread& t : threads) {
    t.join();
  }
  const auto failed = [](double ns) { return ns <= 0; };
  if (n == 0 || std::any_of(out.alone_ns.begin(), out.alone_ns.end(), failed) ||
      std::any_of(out.together_ns.begin(), out.together_ns.end(), failed)) {
    out.cpus.clear();
  }
  return out;
}

}  // namespace kickoff::bench

#endif  // KICKOFF_BENCH_CPU_CAPACITY_H_
