// predict.h: loads a kickoff receiver model and scores the 11 teammates as
// the receiver of a pass. Standalone: one header, the C++17 standard library
// only, so that a team program can copy it in and use it:
//
//   #include "predict.h"
//   kickoff_predict::Model model;
//   std::string error;
//   if (!model.Load("helios2017.high.model", &error)) { ... }
//   std::array<double, 11> p = model.Predict(features);  // features: model.inputs() values
//
// The features are those of the dataset spec for the model's level (92, 352
// or 385 values, in the shards' column order); p[u - 1] is the probability
// that teammate u receives. The file format is described in kickoff's README
// ("Models"); this header reads version 1.
#ifndef KICKOFF_TRAINER_PREDICT_H_
#define KICKOFF_TRAINER_PREDICT_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace kickoff_predict {

class Model {
 public:
  static constexpr int kOutputs = 11;

  bool Load(const std::string& path, std::string* error) {
    std::ifstream in(path);
    if (!in) {
      return Fail(error, path + ": cannot open");
    }
    std::string word, line;
    int version = 0;
    if (!(in >> word >> version) || word != "kickoff-receiver-model") {
      return Fail(error, path + ": not a kickoff receiver model");
    }
    if (version != 1) {
      return Fail(error, path + ": model format " + std::to_string(version) + " is not supported");
    }
    if (!(in >> word >> team_) || word != "team" || !(in >> word >> level_) || word != "level" ||
        !(in >> word) || word != "sizes") {
      return Fail(error, path + ": bad header");
    }
    std::getline(in, line);
    std::istringstream sizes_in(line);
    sizes_.clear();
    for (int s; sizes_in >> s;) {
      if (s <= 0) {
        return Fail(error, path + ": bad layer size");
      }
      sizes_.push_back(s);
    }
    if (sizes_.size() < 2 || sizes_.back() != kOutputs) {
      return Fail(error, path + ": sizes must end in 11 outputs");
    }
    mean_.assign(static_cast<size_t>(sizes_[0]), 0.0f);
    scale_.assign(static_cast<size_t>(sizes_[0]), 1.0f);
    if (!ReadVector(in, "mean", &mean_) || !ReadVector(in, "scale", &scale_)) {
      return Fail(error, path + ": bad standardisation");
    }
    weights_.assign(sizes_.size() - 1, {});
    biases_.assign(sizes_.size() - 1, {});
    for (size_t l = 0; l + 1 < sizes_.size(); ++l) {
      size_t index = 0, rows = 0, cols = 0;
      if (!(in >> word >> index >> rows >> cols) || word != "layer" || index != l ||
          rows != static_cast<size_t>(sizes_[l + 1]) || cols != static_cast<size_t>(sizes_[l])) {
        return Fail(error, path + ": bad layer " + std::to_string(l));
      }
      weights_[l].resize(rows * cols);
      for (float& w : weights_[l]) {
        if (!(in >> w)) {
          return Fail(error, path + ": short layer " + std::to_string(l));
        }
      }
      biases_[l].resize(rows);
      if (!ReadVector(in, "bias", &biases_[l])) {
        return Fail(error, path + ": bad bias of layer " + std::to_string(l));
      }
    }
    if (!(in >> word) || word != "end") {
      return Fail(error, path + ": missing end");
    }
    return true;
  }

  int inputs() const { return sizes_.empty() ? 0 : sizes_[0]; }
  const std::string& team() const { return team_; }
  const std::string& level() const { return level_; }

  // Softmax probabilities over the 11 teammates (uniform numbers 1-11).
  std::array<double, kOutputs> Predict(const float* features) const {
    std::vector<double> h(static_cast<size_t>(inputs()));
    for (size_t i = 0; i < h.size(); ++i) {
      h[i] = (static_cast<double>(features[i]) - mean_[i]) * scale_[i];
    }
    for (size_t l = 0; l < weights_.size(); ++l) {
      const size_t rows = static_cast<size_t>(sizes_[l + 1]), cols = static_cast<size_t>(sizes_[l]);
      std::vector<double> z(rows);
      for (size_t r = 0; r < rows; ++r) {
        double s = biases_[l][r];
        const float* w = &weights_[l][r * cols];
        for (size_t c = 0; c < cols; ++c) {
          s += static_cast<double>(w[c]) * h[c];
        }
        z[r] = l + 1 < weights_.size() ? std::max(0.0, s) : s;
      }
      h = std::move(z);
    }
    std::array<double, kOutputs> p{};
    const double m = *std::max_element(h.begin(), h.end());
    double sum = 0;
    for (size_t k = 0; k < p.size(); ++k) {
      p[k] = std::exp(h[k] - m);
      sum += p[k];
    }
    for (double& v : p) {
      v /= sum;
    }
    return p;
  }
  std::array<double, kOutputs> Predict(const std::vector<float>& features) const {
    return Predict(features.data());
  }

 private:
  static bool Fail(std::string* error, const std::string& what) {
    if (error != nullptr) {
      *error = what;
    }
    return false;
  }
  static bool ReadVector(std::istream& in, const char* name, std::vector<float>* v) {
    std::string word;
    if (!(in >> word) || word != name) {
      return false;
    }
    for (float& x : *v) {
      if (!(in >> x)) {
        return false;
      }
    }
    return true;
  }

  std::string team_, level_;
  std::vector<int> sizes_;
  std::vector<float> mean_, scale_;
  std::vector<std::vector<float>> weights_;  // row-major, rows = outputs of the layer
  std::vector<std::vector<float>> biases_;
};

}  // namespace kickoff_predict

#endif  // KICKOFF_TRAINER_PREDICT_H_
