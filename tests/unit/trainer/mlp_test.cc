#include "trainer/mlp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "tests/support/temp_dir.h"
#include "trainer/predict.h"

namespace kickoff::trainer {
namespace {

using kickoff::testing::ReadFile;
using kickoff::testing::TempDir;
using ::testing::HasSubstr;

// A dataset whose label is the argmax of a fixed random linear map of the
// features (separable), spread over `logs` matches.
Dataset Separable(int rows, int features, int logs, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0, 1);
  std::vector<float> map(static_cast<size_t>(features * kClasses));
  for (float& v : map) {
    v = n(rng);
  }
  Dataset d;
  d.features = features;
  for (int l = 0; l < logs; ++l) {
    d.logs.push_back("log" + std::to_string(l));
  }
  for (int r = 0; r < rows; ++r) {
    int best = 0;
    double best_score = -1e9;
    std::vector<float> x(static_cast<size_t>(features));
    for (float& v : x) {
      v = n(rng) * 0.3f + 0.5f;
    }
    for (int k = 0; k < kClasses; ++k) {
      double s = 0;
      for (int f = 0; f < features; ++f) {
        s += map[static_cast<size_t>(k * features + f)] * (x[static_cast<size_t>(f)] - 0.5);
      }
      if (s > best_score) {
        best_score = s;
        best = k;
      }
    }
    d.x.insert(d.x.end(), x.begin(), x.end());
    d.label.push_back(best);
    d.passer.push_back(best == 0 ? 2 : 1);
    d.group.push_back(r % logs);
  }
  return d;
}

TEST(MlpTest, GradientsMatchFiniteDifferences) {
  Mlp m({6, 5, 4, kClasses}, 3);
  std::mt19937_64 rng(9);
  std::normal_distribution<float> n(0, 1);
  Mlp::Matrix x(6, 7);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    x(i) = n(rng);
  }
  std::vector<int> labels = {0, 3, 10, 5, 5, 1, 7};
  std::vector<Mlp::Matrix> gw;
  std::vector<Mlp::Vector> gb;
  m.Loss(x, labels, &gw, &gb);
  const float eps = 1e-2f;
  // Central difference of the loss in one parameter.
  auto numeric = [&](float& param) {
    const float keep = param;
    param = keep + eps;
    const double up = m.Loss(x, labels, nullptr, nullptr);
    param = keep - eps;
    const double down = m.Loss(x, labels, nullptr, nullptr);
    param = keep;
    return (up - down) / (2 * eps);
  };
  int checked = 0;
  for (size_t l = 0; l < m.weights().size(); ++l) {
    for (Eigen::Index i = 0; i < m.weights()[l].size(); ++i) {
      const double num = numeric(m.weights()[l](i));
      EXPECT_NEAR(gw[l](i), num, 2e-3 + 2e-2 * std::fabs(num)) << "layer " << l << " weight " << i;
      ++checked;
    }
    for (Eigen::Index i = 0; i < m.biases()[l].size(); ++i) {
      const double num = numeric(m.biases()[l](i));
      EXPECT_NEAR(gb[l](i), num, 2e-3 + 2e-2 * std::fabs(num)) << "layer " << l << " bias " << i;
    }
  }
  EXPECT_EQ(checked, 6 * 5 + 5 * 4 + 4 * 11);
}

TEST(MlpTest, LossFallsOnASeparableSet) {
  Dataset d = Separable(6000, 12, 30, 1);
  Split s = SplitByMatch(d, 0.15, 0.15, 1);
  TrainConfig c;
  c.hidden = {64};
  c.epochs = 60;
  c.patience = 60;
  Mlp m;
  auto r = Train(d, s, c, &m);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_GE(r->curve.size(), 10u);
  EXPECT_LT(r->curve.back().train_loss, 0.35 * r->curve.front().train_loss);
  EXPECT_GT(r->test.top1, 0.85);
  EXPECT_GE(r->test.top2, r->test.top1);
  int64_t confusion = 0;
  for (const auto& row : r->test.confusion) {
    for (int64_t v : row) {
      confusion += v;
    }
  }
  EXPECT_EQ(confusion, r->test.n);
}

TEST(MlpTest, SameSeedGivesTheSameModelFile) {
  Dataset d = Separable(800, 8, 10, 2);
  Split s = SplitByMatch(d, 0.2, 0.2, 5);
  TrainConfig c;
  c.hidden = {16, 8};
  c.epochs = 4;
  TempDir dir;
  std::string files[3];
  for (int i = 0; i < 3; ++i) {
    c.seed = i < 2 ? 7 : 8;
    Mlp m;
    ASSERT_TRUE(Train(d, s, c, &m).ok());
    files[i] = dir.File("m" + std::to_string(i));
    ASSERT_TRUE(m.Save(files[i], "low", "T").ok());
  }
  EXPECT_EQ(ReadFile(files[0]), ReadFile(files[1]));
  EXPECT_NE(ReadFile(files[0]), ReadFile(files[2]));
}

TEST(MlpTest, ModelFileRoundTripsAndPredictHeaderAgrees) {
  Dataset d = Separable(600, 9, 6, 3);
  Split s = SplitByMatch(d, 0.2, 0.2, 1);
  TrainConfig c;
  c.hidden = {10, 6};
  c.epochs = 3;
  Mlp m;
  ASSERT_TRUE(Train(d, s, c, &m).ok());
  TempDir dir;
  ASSERT_TRUE(m.Save(dir.File("x.model"), "high", "HELIOS2017").ok());
  auto loaded = Mlp::Load(dir.File("x.model"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  kickoff_predict::Model standalone;
  std::string error;
  ASSERT_TRUE(standalone.Load(dir.File("x.model"), &error)) << error;
  EXPECT_EQ(standalone.inputs(), 9);
  EXPECT_EQ(standalone.team(), "HELIOS2017");
  EXPECT_EQ(standalone.level(), "high");
  for (int64_t r = 0; r < 50; ++r) {
    auto a = m.Predict(d.row(r));
    auto b = loaded->Predict(d.row(r));
    auto p = standalone.Predict(d.row(r));
    double sum = 0;
    for (int k = 0; k < kClasses; ++k) {
      EXPECT_NEAR(a[static_cast<size_t>(k)], b[static_cast<size_t>(k)], 1e-6);
      EXPECT_NEAR(a[static_cast<size_t>(k)], p[static_cast<size_t>(k)], 1e-5);
      sum += p[static_cast<size_t>(k)];
    }
    EXPECT_NEAR(sum, 1.0, 1e-9);
  }
}

TEST(MlpTest, BadModelFilesAreRefusedWithTheReason) {
  TempDir dir;
  kickoff_predict::Model p;
  std::string error;
  EXPECT_FALSE(p.Load(dir.Write("a", "hello 1\n"), &error));
  EXPECT_THAT(error, HasSubstr("not a kickoff receiver model"));
  EXPECT_FALSE(p.Load(dir.Write("b", "kickoff-receiver-model 2\n"), &error));
  EXPECT_THAT(error, HasSubstr("model format 2 is not supported"));
  EXPECT_THAT(Mlp::Load(dir.File("b")).status().message(),
              HasSubstr("model format 2 is not supported"));
  EXPECT_FALSE(p.Load(
      dir.Write("c",
                "kickoff-receiver-model 1\nteam T\nlevel low\nsizes 3 11\nmean 0 0 0\nscale 1 1\n"),
      &error));
  EXPECT_THAT(error, HasSubstr("bad standardisation"));
  EXPECT_EQ(Mlp::Load(dir.File("missing")).status().code(), StatusCode::kNotFound);
}

TEST(SplitTest, NoMatchIsOnTwoSides) {
  Dataset d = Separable(2000, 3, 37, 4);
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Split s = SplitByMatch(d, 0.15, 0.15, seed);
    std::vector<int> part(d.logs.size(), -1);
    int which = 0;
    for (const auto* rows : {&s.train, &s.validation, &s.test}) {
      for (int64_t r : *rows) {
        int& p = part[static_cast<size_t>(d.group[static_cast<size_t>(r)])];
        ASSERT_TRUE(p == -1 || p == which)
            << "log " << d.group[static_cast<size_t>(r)] << " seed " << seed;
        p = which;
      }
      ++which;
    }
    EXPECT_EQ(s.train.size() + s.validation.size() + s.test.size(), static_cast<size_t>(d.rows()));
    EXPECT_EQ(s.test_logs.size(), 6u);  // 37 x 0.15, rounded
    EXPECT_EQ(s.validation_logs.size(), 6u);
    EXPECT_EQ(s.train_logs.size(), 25u);
  }
  // Three matches: one each.
  Dataset small = Separable(30, 3, 3, 5);
  Split s = SplitByMatch(small, 0.15, 0.15, 1);
  EXPECT_EQ(s.train_logs.size(), 1u);
  EXPECT_EQ(s.validation_logs.size(), 1u);
  EXPECT_EQ(s.test_logs.size(), 1u);
}

TEST(SubsampleTest, CapsWithAFixedSeed) {
  Dataset a = Separable(1000, 4, 5, 6);
  Dataset b = a;
  Subsample(&a, 300, 11);
  Subsample(&b, 300, 11);
  ASSERT_EQ(a.rows(), 300);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.label, b.label);
  Dataset c = Separable(1000, 4, 5, 6);
  Subsample(&c, 300, 12);
  EXPECT_NE(a.x, c.x);
  Subsample(&c, 5000, 1);  // fewer rows than the cap: unchanged
  EXPECT_EQ(c.rows(), 300);
}

TEST(BaselinesTest, MostFrequentAndNearestTeamMate) {
  Dataset d;
  d.features = 92;
  d.logs = {"a"};
  // Ball at the centre; tm02 at 5 m, tm03 at 10 m, the rest missing; passer tm01 at the ball.
  auto add = [&](int label) {
    std::vector<float> x(92, -2.0f);
    x[0] = 0.5f;
    x[1] = 0.5f;
    auto put = [&](int unum, double px, double py) {
      x[static_cast<size_t>(4 + 2 * (unum - 1))] = static_cast<float>((px + 52.5) / 105);
      x[static_cast<size_t>(5 + 2 * (unum - 1))] = static_cast<float>((py + 34) / 68);
    };
    put(1, 0.3, 0);
    put(2, 5, 0);
    put(3, 0, 10);
    d.x.insert(d.x.end(), x.begin(), x.end());
    d.label.push_back(label);
    d.passer.push_back(1);
    d.group.push_back(0);
  };
  add(1);  // tm02, the nearest
  add(2);  // tm03, second nearest
  add(2);
  add(5);
  std::vector<int64_t> rows = {0, 1, 2, 3};
  Baselines b = EvaluateBaselines(d, rows, rows);
  EXPECT_DOUBLE_EQ(b.most_frequent_top1, 0.5);  // label 2, twice
  EXPECT_DOUBLE_EQ(b.most_frequent_top2, 0.75);
  EXPECT_DOUBLE_EQ(b.nearest_top1, 0.25);
  EXPECT_DOUBLE_EQ(b.nearest_top2, 0.75);
}

}  // namespace
}  // namespace kickoff::trainer
