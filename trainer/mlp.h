// Mlp: the receiver-prediction network. A feed-forward net on Eigen (float):
// inputs standardised with the training set's statistics, hidden ReLU layers
// (default 256 then 64), 11 softmax outputs (the teammates by uniform
// number), softmax cross-entropy, Adam on mini-batches, early stopping on
// validation top-1. A fixed seed gives the same model (single-threaded, so
// the order of every sum is fixed).
//
// The model file (Save/Load, format in README "Models") is what
// trainer/predict.h reads in a team program.
#ifndef KICKOFF_TRAINER_MLP_H_
#define KICKOFF_TRAINER_MLP_H_

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/train_defaults.h"
#include "trainer/dataset.h"

namespace kickoff::trainer {

struct TrainConfig {
  std::vector<int> hidden{train_defaults::kHidden.begin(), train_defaults::kHidden.end()};
  int epochs = train_defaults::kEpochs;
  int batch_size = train_defaults::kBatchSize;
  double learning_rate = train_defaults::kLearningRate;
  int patience =
      train_defaults::kPatience;  // epochs without a better validation top-1 before stopping
  uint64_t seed = train_defaults::kSeed;
};

struct EpochStats {
  int epoch = 0;  // 1-based
  double train_loss = 0;
  double validation_loss = 0;
  double validation_top1 = 0, validation_top2 = 0;
};

struct Accuracy {
  int64_t n = 0;
  double loss = 0;
  double top1 = 0, top2 = 0;
  std::array<std::array<int64_t, kClasses>, kClasses> confusion{};  // [label][predicted]
};

class Mlp {
 public:
  using Matrix = Eigen::MatrixXf;
  using Vector = Eigen::VectorXf;

  Mlp() = default;
  // sizes: inputs, hidden..., 11. He-initialised weights from the seed.
  Mlp(const std::vector<int>& sizes, uint64_t seed);

  // Scores (logits) of every column of raw (unstandardised) inputs x
  // (inputs x n): 11 x n.
  Matrix Logits(const Matrix& x) const;
  // Softmax probabilities of one sample.
  std::array<double, kClasses> Predict(const float* features) const;

  // Mean cross-entropy of the standardised columns xs against labels, and
  // with grads the gradients (same layout as the layers).
  double Loss(const Matrix& xs, const std::vector<int>& labels, std::vector<Matrix>* grad_w,
              std::vector<Vector>* grad_b) const;

  Status Save(const std::string& path, const std::string& level, const std::string& team) const;
  static Result<Mlp> Load(const std::string& path);

  const std::vector<int>& sizes() const { return sizes_; }
  std::vector<Matrix>& weights() { return w_; }
  std::vector<Vector>& biases() { return b_; }
  Vector& mean() { return mean_; }
  Vector& scale() { return scale_; }  // 1 / standard deviation
  Matrix Standardise(const Matrix& x) const;

 private:
  std::vector<int> sizes_;
  std::vector<Matrix> w_;  // layer l: sizes[l+1] x sizes[l]
  std::vector<Vector> b_;
  Vector mean_, scale_;
};

struct TrainReport {
  std::vector<EpochStats> curve;
  int best_epoch = 0;
  int64_t train_n = 0;
  Accuracy validation, test;
};

// Trains on split.train with early stopping on split.validation and
// measures split.test with the best epoch's weights. progress is called
// after every epoch.
Result<TrainReport> Train(const Dataset& d, const Split& split, const TrainConfig& config,
                          Mlp* model, const std::function<void(const EpochStats&)>& progress = {});

// Top-1 / top-2 accuracy, loss and confusion of a model on some rows.
Accuracy Evaluate(const Mlp& model, const Dataset& d, const std::vector<int64_t>& rows);

// The simple baselines on some rows: the most frequent receiver of the
// training rows; the team-mate nearest the ball (from the level-L
// positions, the passer excluded); and the holder itself, then the nearest
// team-mate (what a possession sample's label rule gives away: a pass
// sample's label is never its passer, so there it scores 0 in top-1).
struct Baselines {
  double most_frequent_top1 = 0, most_frequent_top2 = 0;
  double nearest_top1 = 0, nearest_top2 = 0;
  double holder_top1 = 0, holder_top2 = 0;
};
Baselines EvaluateBaselines(const Dataset& d, const std::vector<int64_t>& train_rows,
                            const std::vector<int64_t>& rows);

}  // namespace kickoff::trainer

#endif  // KICKOFF_TRAINER_MLP_H_
