// The librcsc kit's ReceiverPredictor (integrations/librcsc/kickoff_receiver.h):
// a good model file predicts as trainer/predict.h does on the extractor's
// features; a missing, damaged or hostile one leaves it off with one line
// on the stream, and nothing throws or waits.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/pass_features.h"
#include "integrations/librcsc/kickoff_receiver.h"
#include "tests/support/temp_dir.h"
#include "trainer/mlp.h"

namespace kickoff_librcsc {
namespace {

using kickoff::testing::ReadFile;
using kickoff::testing::TempDir;

// A world with everyone known, somewhere on the pitch.
WorldSnapshot SomeWorld() {
  WorldSnapshot w;
  w.ball = {3.2, -4.1, 0.8, -0.3};
  for (size_t i = 0; i < 11; ++i) {
    const double k = static_cast<double>(i);
    w.ours[i] = {true, -40 + 7 * k, -30 + 5.5 * k, 0.1 * k - 0.5, 0.2 - 0.03 * k};
    w.theirs[i] = {true, 45 - 8 * k, 28 - 5 * k, 0.4 - 0.07 * k, 0.05 * k};
  }
  w.theirs[4].known = false;
  return w;
}

// The same world as the extractor's TeamFrame for a holder of `passing`.
kickoff::analysis::TeamFrame ExtractorFrame(const WorldSnapshot& w, Team passing) {
  const double s = passing == Team::kOurs ? 1 : -1;
  kickoff::analysis::TeamFrame f;
  f.ball_x = s * w.ball.x;
  f.ball_y = s * w.ball.y;
  f.ball_vx = s * w.ball.vx;
  f.ball_vy = s * w.ball.vy;
  const auto& first = passing == Team::kOurs ? w.ours : w.theirs;
  const auto& second = passing == Team::kOurs ? w.theirs : w.ours;
  for (size_t i = 0; i < 11; ++i) {
    for (auto [p, slot] : {std::pair{&first[i], i}, std::pair{&second[i], i + 11}}) {
      f.slots[slot] = {p->known, s * p->x, s * p->y, s * p->vx, s * p->vy};
    }
  }
  return f;
}

std::string SaveModel(const TempDir& dir, const std::string& name, int inputs,
                      const std::string& level) {
  kickoff::trainer::Mlp m({inputs, 16, 8, 11}, 7);
  for (int i = 0; i < inputs; ++i) {
    m.mean()(i) = 0.4f;
    m.scale()(i) = 2.0f;
  }
  const std::string path = dir.File(name);
  EXPECT_TRUE(m.Save(path, level, "HELIOS").ok());
  return path;
}

TEST(ReceiverPredictorTest, PredictsAsPredictHOnTheExtractorsFeatures) {
  TempDir dir;
  for (auto [inputs, level] :
       {std::pair{92, "low"}, std::pair{352, "mid"}, std::pair{385, "high"}}) {
    const std::string path = SaveModel(dir, std::string(level) + ".model", inputs, level);
    std::ostringstream log;
    ReceiverPredictor model(path, log);
    ASSERT_TRUE(model.on()) << log.str();
    EXPECT_EQ(log.str(), "");
    EXPECT_EQ(LevelName(model.level()), std::string(level));
    EXPECT_EQ(model.team(), "HELIOS");

    kickoff_predict::Model reference;
    std::string error;
    ASSERT_TRUE(reference.Load(path, &error)) << error;
    for (Team passing : {Team::kOurs, Team::kTheirs}) {
      const WorldSnapshot w = SomeWorld();
      kickoff::analysis::FeatureVector all;
      kickoff::analysis::ComputePassFeatures(ExtractorFrame(w, passing), &all);
      const std::vector<float> x(all.begin(), all.begin() + inputs);
      const auto want = reference.Predict(x);
      const auto got = model.Predict(w, passing);
      ASSERT_TRUE(got.has_value());
      for (size_t k = 0; k < 11; ++k) {
        EXPECT_EQ((*got)[k], want[k]) << level << " receiver " << k + 1;
      }
      EXPECT_NEAR(std::accumulate(got->begin(), got->end(), 0.0), 1.0, 1e-9);
    }
    EXPECT_EQ(model.predictions(), 2);
    EXPECT_EQ(model.failures(), 0);
    EXPECT_GT(model.mean_micros(), 0.0);
    EXPECT_NE(model.SummaryLine().find("2 predictions, 0 failed"), std::string::npos)
        << model.SummaryLine();
  }
}

// Each bad file: the predictor is off, says why in exactly one line, and
// answers nullopt; none of them throws or blocks.
TEST(ReceiverPredictorTest, ABadModelFileLeavesItOffWithOneLine) {
  TempDir dir;
  const std::string good = ReadFile(SaveModel(dir, "good.model", 385, "high"));
  ASSERT_FALSE(good.empty());
  const std::string fifo = dir.File("fifo.model");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string wrong_level = good;
  wrong_level.replace(wrong_level.find("level high"), 10, "level mid");
  std::string unknown_level = good;
  unknown_level.replace(unknown_level.find("level high"), 10, "level top");
  std::string huge = good;
  huge.replace(huge.find("sizes 385 16"), 12, "sizes 385 900000");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {dir.File("absent.model"), "no such file"},
      {dir.path(), "not a regular file"},
      {fifo, "not a regular file"},
      {dir.Write("empty.model", ""), "bad header"},
      {dir.Write("text.model", "hello world\n"), "bad header"},
      {dir.Write("truncated.model", good.substr(0, good.size() / 2)), ""},
      {dir.Write("wrong_level.model", wrong_level), "needs 352 inputs, the model has 385"},
      {dir.Write("unknown_level.model", unknown_level), "unknown level \"top\""},
      {dir.Write("huge.model", huge), "more numbers than the file holds"},
  };
  for (const auto& [path, why] : cases) {
    std::ostringstream log;
    const auto start = std::chrono::steady_clock::now();
    ReceiverPredictor model(path, log);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5)) << path;
    EXPECT_FALSE(model.on()) << path;
    const std::string line = log.str();
    EXPECT_EQ(line.rfind("kickoff: receiver model off: " + path + ": ", 0), 0u) << line;
    EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << line;
    EXPECT_NE(line.find(why), std::string::npos) << line;
    EXPECT_FALSE(model.Predict(SomeWorld(), Team::kTheirs).has_value());
    EXPECT_EQ(model.predictions(), 0);
    EXPECT_EQ(model.SummaryLine(), "kickoff: receiver model off (" + model.why_off() + ")");
  }
}

TEST(ReceiverPredictorTest, NoModelIsOffWithoutAWord) {
  ReceiverPredictor model;
  EXPECT_FALSE(model.on());
  EXPECT_FALSE(model.Predict(SomeWorld(), Team::kOurs).has_value());
  EXPECT_EQ(model.SummaryLine(), "kickoff: receiver model off (no model given)");
}

}  // namespace
}  // namespace kickoff_librcsc
