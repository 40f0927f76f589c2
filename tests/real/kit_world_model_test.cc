// The librcsc kit on a real rcsc::WorldModel (ctest label `real`): the
// probe tests/real/kit_probe.cc is compiled as a team compiles the kit
// (C++17, against the librcsc of KICKOFF_RCSS_PREFIX) and fed, as a player
// of each side, the fullstate messages rcssserver would have sent for the
// play_on records of a real log of ../shared/data. Each cycle its holder and
// features (through the kit's WorldModel adapter) must be the extractor's
// for the same record. Skips, saying why, when the prefix is unset.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/pass_detector.h"
#include "analysis/pass_features.h"
#include "analysis/possession_detector.h"
#include "analysis/rcg_reader.h"
#include "tests/real/kit_probe_input.h"
#include "tests/support/real_stack.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "trainer/mlp.h"

namespace kickoff::testing {
namespace {

using analysis::LogContext;
using analysis::RcgShow;

constexpr size_t kMaxCycles = 2500;  // the log's first play_on records

struct Groups {
  static constexpr std::array<std::pair<const char*, size_t>, 9> kEnds = {{{"L ball", 4},
                                                                           {"L positions", 48},
                                                                           {"L velocities", 92},
                                                                           {"M ball-point", 110},
                                                                           {"M ball-player", 154},
                                                                           {"M player-point", 352},
                                                                           {"H free angle", 363},
                                                                           {"H min tm dist", 374},
                                                                           {"H min op dist", 385}}};
  std::array<double, 9> max_diff{};
  void Add(const analysis::FeatureVector& want, const std::vector<double>& got) {
    size_t begin = 0;
    for (size_t g = 0; g < kEnds.size(); ++g) {
      for (size_t i = begin; i < kEnds[g].second; ++i) {
        max_diff[g] = std::max(max_diff[g], std::fabs(want[i] - got[i]));
      }
      begin = kEnds[g].second;
    }
  }
};

// The probe, compiled once, and its input from the log, written once.
class KitWorldModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string prefix = RealPrefix();
    if (prefix.empty()) {
      skip_ =
          "KICKOFF_RCSS_PREFIX is not set: these tests compile the kit against the librcsc "
          "installed there (../shared/rcss/build.sh PREFIX)";
      return;
    }
    const std::string log_path = SharedData("20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz");
    if (!std::filesystem::exists(log_path)) {
      skip_ = log_path + " is not here (../shared/data is not next to this checkout)";
      return;
    }
    dir_ = new TempDir;
    recorder_ = new LogRecorder(kMaxCycles);
    build_ =
        RunCommand({"c++", "-std=c++17", "-O1", "-Wall", "-Wextra", "-I" + prefix + "/include",
                    "-I" + SourcePath(""), SourcePath("tests/real/kit_probe.cc"), "-o", Probe(),
                    "-L" + prefix + "/lib", "-lrcsc", "-lz", "-Wl,-rpath," + prefix + "/lib"},
                   {}, std::chrono::seconds(180));
    input_ok_ = WriteProbeInput(log_path, Input(), recorder_);
  }
  static void TearDownTestSuite() {
    delete recorder_;
    delete dir_;
    recorder_ = nullptr;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!skip_.empty()) {
      GTEST_SKIP() << skip_;
    }
    ASSERT_EQ(build_.code, 0) << build_.err;
    ASSERT_TRUE(input_ok_);
    ASSERT_EQ(recorder_->shows.size(), kMaxCycles);
  }

  static std::string Probe() { return dir_->File("kit_probe"); }
  static std::string Input() { return dir_->File("input.txt"); }

  static inline std::string skip_;
  static inline TempDir* dir_ = nullptr;
  static inline LogRecorder* recorder_ = nullptr;
  static inline CommandOutput build_;
  static inline bool input_ok_ = false;
};

TEST_F(KitWorldModelTest, TheKitCompilesAsCxx17WithoutWarnings) { EXPECT_EQ(build_.err, ""); }

TEST_F(KitWorldModelTest, AWorldModelFedFullstateGivesTheExtractorsHoldersAndFeatures) {
  const LogRecorder& r = *recorder_;
  TempDir dir;
  int64_t rows = 0, held = 0;
  for (char side : {'l', 'r'}) {
    const int self = AlwaysPresent(r.shows, side);
    ASSERT_GT(self, 0);
    const std::string output = dir.File(std::string("features.") + side);
    const CommandOutput ran =
        RunCommand({Probe(), std::string(1, side), std::to_string(self), Input(), output}, {},
                   std::chrono::seconds(120));
    ASSERT_EQ(ran.code, 0) << ran.err;
    std::ifstream in(output);
    Groups groups;
    std::string line;
    for (const RcgShow& show : r.shows) {
      ASSERT_TRUE(std::getline(in, line)) << "the probe stopped before cycle " << show.time;
      std::istringstream fields(line);
      int holder = 0;
      std::vector<double> got(analysis::kHighFeatureCount);
      fields >> holder;
      for (double& v : got) {
        fields >> v;
      }
      ASSERT_TRUE(fields) << "bad line for cycle " << show.time;
      const std::optional<size_t> want = analysis::HolderOf(show, r.log);
      ASSERT_EQ(holder, want ? static_cast<int>(*want) : -1)
          << "cycle " << show.time << ", agent " << side << self;
      const size_t index = want ? *want : (side == 'l' ? 0 : 11);
      groups.Add(analysis::MakeSample(show, index, index, r.log).features, got);
      ++rows;
      held += want ? 1 : 0;
    }
    for (size_t g = 0; g < groups.kEnds.size(); ++g) {
      std::printf("[kit world model] agent %c%d: %-14s largest difference %g\n", side, self,
                  groups.kEnds[g].first, groups.max_diff[g]);
      EXPECT_LE(groups.max_diff[g], 1e-12) << groups.kEnds[g].first;
    }
  }
  std::printf("[kit world model] %lld rows compared (%lld with a holder)\n",
              static_cast<long long>(rows), static_cast<long long>(held));
  EXPECT_EQ(rows, 2 * static_cast<int64_t>(kMaxCycles));
  EXPECT_GT(held, 500);
}

// In a real librcsc program: a model loaded once predicts for every held
// cycle through the adapter; a damaged one leaves the player running, with
// one line saying why and a summary that says it was off.
TEST_F(KitWorldModelTest, AModelPredictsEachHeldCycleAndADamagedOneIsOffWithoutHarm) {
  TempDir dir;
  const std::string good = dir.File("good.model");
  ASSERT_TRUE(trainer::Mlp({385, 256, 64, 11}, 3).Save(good, "high", "LEFT").ok());
  const std::string text = ReadFile(good);
  const std::string bad = dir.Write("bad.model", text.substr(0, text.size() / 3));
  const int self = AlwaysPresent(recorder_->shows, 'l');
  int64_t held = 0;
  for (const analysis::RcgShow& show : recorder_->shows) {
    held += analysis::HolderOf(show, recorder_->log) ? 1 : 0;
  }

  const CommandOutput on =
      RunCommand({Probe(), "l", std::to_string(self), Input(), dir.File("out.good"), good}, {},
                 std::chrono::seconds(120));
  ASSERT_EQ(on.code, 0) << on.err;
  EXPECT_NE(on.out.find("calls " + std::to_string(held) + "\n"), std::string::npos) << on.out;
  EXPECT_NE(on.err.find("kickoff: receiver model on (" + good + ", team LEFT, level high): " +
                        std::to_string(held) + " predictions, 0 failed"),
            std::string::npos)
      << on.err;
  std::printf("[kit world model] in the probe: %s", on.out.c_str());

  const CommandOutput off =
      RunCommand({Probe(), "l", std::to_string(self), Input(), dir.File("out.bad"), bad}, {},
                 std::chrono::seconds(120));
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_NE(off.out.find("calls 0\n"), std::string::npos) << off.out;
  EXPECT_NE(off.err.find("kickoff: receiver model off: " + bad + ": "), std::string::npos)
      << off.err;
  EXPECT_NE(off.err.find("kickoff: receiver model off (" + bad + ": "), std::string::npos)
      << off.err;
  EXPECT_EQ(ReadFile(dir.File("out.bad")), ReadFile(dir.File("out.good")))
      << "the model changes nothing else";
}

}  // namespace
}  // namespace kickoff::testing
