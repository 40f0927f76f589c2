// kit_probe: a small librcsc program for tests/real/kit_world_model_test.cc.
// It builds a real rcsc::WorldModel as a player's would be, fed with
// fullstate messages, and writes what the kit (integrations/librcsc/
// kickoff_librcsc.h) makes of it each cycle. Compiled by the test against
// the prefix's librcsc as a team compiles: C++17, the kit by include path.
//
//   kit_probe SIDE UNUM INPUT OUTPUT [MODEL]
//     SIDE l or r, UNUM the agent's uniform number (it must be on the
//     pitch in every message); INPUT lines:
//       S (server_param ...)     the server's parameters
//       T (player_type ...)      one player type
//       F (fullstate ...)        one cycle, as rcssserver sends it
//     OUTPUT: one line per F: the holder as a log index (0-10 the left
//     team's 1-11, 11-21 the right's; -1 for none), then the 385 features
//     of that holder's team (of ours when there is none), %.17g.
//     With MODEL, each cycle with a holder also asks the model, through
//     the adapter (kickoff_librcsc::Predict: the snapshot of the
//     WorldModel, the features, the network), each call timed alone; at
//     the end stdout gets "calls N", "us_median X", "us_p99 Y" (wall) and
//     "cpu_us_median X", "cpu_us_p99 Y" (the thread's CPU time), and stderr
//     the predictor's summary line.
// Exit 0, or 2 with a line on stderr for a bad argument or input.
#include <rcsc/common/audio_memory.h>
#include <rcsc/common/player_type.h>
#include <rcsc/common/server_param.h>
#include <rcsc/game_mode.h>
#include <rcsc/game_time.h>
#include <rcsc/player/action_effector.h>
#include <rcsc/player/fullstate_sensor.h>
#include <rcsc/player/localization_default.h>
#include <rcsc/player/player_agent.h>
#include <rcsc/player/world_model.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "integrations/librcsc/kickoff_librcsc.h"

namespace {

constexpr double kClientVersion = 18;

// PlayerAgent is abstract; the probe never runs it.
class ProbeAgent : public rcsc::PlayerAgent {
 protected:
  void actionImpl() override {}
};

int Fail(const std::string& what) {
  std::cerr << "kit_probe: " << what << std::endl;
  return 2;
}

int LogIndex(const kickoff_librcsc::Holder& h, rcsc::SideID our_side) {
  const bool left = (h.team == kickoff_librcsc::Team::kOurs) == (our_side == rcsc::LEFT);
  return (left ? 0 : 11) + h.unum - 1;
}

double ThreadCpuMicros() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) / 1e3;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) {
    return 0;
  }
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

// A player's WorldModel, fed one fullstate message a cycle.
class ProbeWorld {
 public:
  ProbeWorld(rcsc::SideID side, int unum) : side_(side), unum_(unum), act_(agent_) {
    wm_.setAudioMemory(std::make_shared<rcsc::AudioMemory>());  // as PlayerAgent sets up its own
    wm_.setLocalization(std::make_shared<rcsc::LocalizationDefault>());
  }

  // One cycle: false when the WorldModel cannot be set up.
  bool Step(const char* msg) {
    if (cycle_ == 0 && !wm_.init("KitProbe", side_, unum_, unum_ == 1, kClientVersion)) {
      return false;
    }
    // Each message is a cycle of its own (the log's play_on records), in
    // play_on as the referee would have said (in other modes librcsc moves
    // the ball to where the set play restarts).
    const rcsc::GameTime now(++cycle_, 0);
    rcsc::FullstateSensor fullstate;
    fullstate.parse(msg, side_, kClientVersion, now);
    if (cycle_ == 1) {
      rcsc::GameMode mode;
      mode.update("play_on", now);
      wm_.updateGameMode(mode, now);
      // What the server's (change_player_type UNUM TYPE) tells each teammate.
      for (const rcsc::FullstateSensor::PlayerT& p : fullstate.ourPlayers()) {
        wm_.setOurPlayerType(p.unum_, p.type_);
      }
    }
    wm_.updateAfterFullstate(fullstate, act_, now);
    wm_.updateJustBeforeDecision(act_, now);
    return true;
  }

  const rcsc::WorldModel& wm() const { return wm_; }

 private:
  rcsc::SideID side_;
  int unum_;
  ProbeAgent agent_;  // only for the ActionEffector: no connection is made
  rcsc::ActionEffector act_;
  rcsc::WorldModel wm_;
  long cycle_ = 0;
};

// Wall and CPU microseconds of each model call.
struct CallTimes {
  std::vector<double> wall, cpu;
};

// The model's call on a held cycle, timed; false when it gives nothing.
bool TimedPredict(kickoff_librcsc::ReceiverPredictor& model, const rcsc::WorldModel& wm,
                  kickoff_librcsc::Team team, CallTimes* times) {
  const double cpu = ThreadCpuMicros();
  const auto start = std::chrono::steady_clock::now();
  const auto p = kickoff_librcsc::Predict(model, wm, team);
  const auto end = std::chrono::steady_clock::now();
  times->cpu.push_back(ThreadCpuMicros() - cpu);
  times->wall.push_back(std::chrono::duration<double, std::micro>(end - start).count());
  return p.has_value();
}

}  // namespace

int main(int argc, char** argv) {
  if ((argc != 5 && argc != 6) || (std::string(argv[1]) != "l" && std::string(argv[1]) != "r")) {
    return Fail("usage: kit_probe l|r UNUM INPUT OUTPUT [MODEL]");
  }
  const rcsc::SideID side = argv[1][0] == 'l' ? rcsc::LEFT : rcsc::RIGHT;
  const int unum = std::atoi(argv[2]);
  std::ifstream in(argv[3]);
  std::FILE* out = std::fopen(argv[4], "w");
  if (!in || out == nullptr || unum < 1 || unum > 11) {
    return Fail("cannot open the input or output, or bad UNUM");
  }
  kickoff_librcsc::ReceiverPredictor model = argc == 6 ? kickoff_librcsc::ReceiverPredictor(argv[5])
                                                       : kickoff_librcsc::ReceiverPredictor();
  CallTimes times;
  ProbeWorld world(side, unum);
  for (std::string line; std::getline(in, line);) {
    const char* msg = line.size() < 3 ? "" : line.c_str() + 2;
    if (line[0] == 'S') {
      rcsc::ServerParam::instance().parse(msg, kClientVersion);
    } else if (line[0] == 'T') {
      rcsc::PlayerTypeSet::instance().insert(rcsc::PlayerType(msg, kClientVersion));
    } else if (line[0] != 'F' || !world.Step(msg)) {
      return Fail("bad line, or WorldModel::init failed: " + line.substr(0, 20));
    } else {
      const rcsc::WorldModel& wm = world.wm();
      const std::optional<kickoff_librcsc::Holder> holder = kickoff_librcsc::HolderOf(wm);
      const kickoff_librcsc::Team team = holder ? holder->team : kickoff_librcsc::Team::kOurs;
      if (holder && model.on() && !TimedPredict(model, wm, team, &times)) {
        return Fail("the model gave no probabilities");
      }
      std::fprintf(out, "%d", holder ? LogIndex(*holder, side) : -1);
      for (double v : kickoff_librcsc::FeaturesOf(wm, team)) {
        std::fprintf(out, " %.17g", v);
      }
      std::fputc('\n', out);
    }
  }
  if (argc == 6) {
    std::printf("calls %zu\nus_median %.1f\nus_p99 %.1f\ncpu_us_median %.1f\ncpu_us_p99 %.1f\n",
                times.wall.size(), Percentile(times.wall, 0.5), Percentile(times.wall, 0.99),
                Percentile(times.cpu, 0.5), Percentile(times.cpu, 0.99));
    std::cerr << model.SummaryLine() << std::endl;
  }
  return std::fclose(out) == 0 ? 0 : Fail("cannot write the output");
}
