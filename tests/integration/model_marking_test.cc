// The Cyrus2018 marking with a trained model (issue: close the loop): on the
// states of a real minisim match (fixed seeds), the cyrus2018 brain with a
// receiver model of the opponent picks other marking pairs than cyrus2017 in
// some defending cycles, and without a model exactly the same ones.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>

#include "analysis/pass_detector.h"
#include "sim/common/playmode.h"
#include "sim/team/brain.h"
#include "tests/support/minisim_run.h"
#include "tests/support/temp_dir.h"
#include "trainer/mlp.h"
#include "trainer/predict.h"

namespace kickoff {
namespace {

using namespace std::chrono_literals;

// The game log's shows as the worlds a team sees, with their play modes.
struct Worlds : analysis::RcgHandler {
  std::vector<sim::WorldView> views;
  sim::PlayMode mode = sim::PlayMode::kBeforeKickOff;
  void OnPlayMode(int, std::string_view m) override { mode = sim::ParsePlayMode(m).value_or(mode); }
  void OnShow(const analysis::RcgShow& s) override {
    sim::WorldView v;
    v.time = s.time;
    v.mode = mode;
    v.ball = {s.ball_x, s.ball_y};
    v.ball_vel = {s.ball_vx, s.ball_vy};
    for (size_t i = 0; i < 22; ++i) {
      const analysis::RcgPlayer& p = s.players[i];
      sim::SeenPlayer& q = v.players[i < 11 ? 0 : 1][i % 11];
      q.present = p.present();
      q.goalie = (p.state & 0x8) != 0;
      q.pos = {p.x, p.y};
      q.vel = {p.vx, p.vy};
      q.body = p.body;
    }
    views.push_back(v);
  }
};

// Long on purpose: two whole matches, with and without the model, and
// their marking pairs compared.
TEST(ModelMarkingTest, TheModelChangesTheMarkingPairs) {
  testing::Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({}, &why)) << why;
  sim.StartTeams();  // CYRUS2018 (cyrus2018, no model) on the left, HELIOS2017 on the right
  ASSERT_TRUE(sim.WaitServer(60s).has_value());

  // A receiver model of HELIOS2017 from this match's passes.
  trainer::Dataset d;
  d.features = analysis::kHighFeatureCount;
  d.logs = {"m"};
  analysis::PassDetector detector([&](const analysis::PassSample& s) {
    if (s.team == "HELIOS2017") {
      d.x.insert(d.x.end(), s.features.begin(), s.features.end());
      d.label.push_back(s.receiver - 1);
      d.passer.push_back(s.passer);
      d.group.push_back(0);
    }
  });
  Worlds worlds;
  ASSERT_TRUE(analysis::ReadRcg(sim.Rcg(), detector).ok());
  ASSERT_TRUE(analysis::ReadRcg(sim.Rcg(), worlds).ok());
  ASSERT_GT(d.rows(), 50);
  trainer::Split split;
  for (int64_t r = 0; r < d.rows(); ++r) {
    split.train.push_back(r);
  }
  split.validation = split.train;
  trainer::TrainConfig config;
  config.hidden = {32};
  config.epochs = 15;
  trainer::Mlp mlp;
  ASSERT_TRUE(trainer::Train(d, split, config, &mlp).ok());
  ASSERT_TRUE(mlp.Save(sim.dir().File("helios.model"), "high", "HELIOS2017").ok());
  auto model = std::make_shared<kickoff_predict::Model>();
  std::string error;
  ASSERT_TRUE(model->Load(sim.dir().File("helios.model"), &error)) << error;

  sim::TeamBrain cyrus2017(*sim::FindStyle("cyrus2017"), 'l', 1);
  sim::TeamBrain with_model(*sim::FindStyle("cyrus2018"), 'l', 1);
  sim::TeamBrain without_model(*sim::FindStyle("cyrus2018"), 'l', 1);
  with_model.SetModel(model);
  ASSERT_TRUE(with_model.uses_model());
  ASSERT_FALSE(without_model.uses_model());
  auto same = [](const std::vector<sim::MarkAssignment>& a,
                 const std::vector<sim::MarkAssignment>& b) {
    if (a.size() != b.size()) {
      return false;
    }
    for (size_t i = 0; i < a.size(); ++i) {
      if (a[i].defender != b[i].defender || a[i].opponent != b[i].opponent) {
        return false;
      }
    }
    return true;
  };
  int defending = 0, changed = 0;
  for (const sim::WorldView& v : worlds.views) {
    cyrus2017.Decide(v);
    with_model.Decide(v);
    without_model.Decide(v);
    ASSERT_TRUE(same(cyrus2017.marks(), without_model.marks())) << "cycle " << v.time;
    if (cyrus2017.marks().empty()) {
      continue;
    }
    ++defending;
    changed += same(cyrus2017.marks(), with_model.marks()) ? 0 : 1;
    const auto p = with_model.PassProbabilities();
    double sum = 0;
    for (double x : p) {
      sum += x;
    }
    ASSERT_NEAR(sum, 1.0, 1e-9);
  }
  // Cyrus defends in hundreds of cycles of a match; the weights reorder the
  // threats in most of them (1273 of 1865 when this was written).
  EXPECT_GT(defending, 200);
  EXPECT_GT(changed, defending / 20) << changed << " of " << defending << " defending cycles";
  EXPECT_LT(changed, defending);
  std::printf("defending cycles %d, marking changed by the model in %d\n", defending, changed);
}

}  // namespace
}  // namespace kickoff
