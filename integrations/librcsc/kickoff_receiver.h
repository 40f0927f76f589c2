// kickoff_receiver.h: ReceiverPredictor, a kickoff receiver model (the file
// `kickoff train` writes, read by trainer/predict.h) loaded once and asked,
// for a ball holder, the probability that each of the holder's teammates
// (uniform numbers 1-11) receives the next pass. Part of the librcsc kit
// (integrations/librcsc/README.md); C++17 standard library and
// trainer/predict.h only. kickoff_librcsc.h adds the call on an
// rcsc::WorldModel.
//
// The feature level is the model file's own (its `level` line; its input
// count must be that level's 92, 352 or 385).
//
// Never fatal: a model that is missing, unreadable, not a regular file,
// larger than kMaxModelBytes, or damaged leaves the predictor off, and the
// constructor writes one line saying why to the stream it is given (stderr
// by default): "kickoff: receiver model off: <file>: <reason>". An off
// predictor answers nullopt at once. No exception leaves this class.
//
// Cost: loading reads the whole file (a 385-256-64-11 model, 1.4 MB of text,
// in tens of milliseconds): do it once at the player's start, never inside a
// cycle. A prediction is the features plus one forward pass (README: the
// measured median and p99). Not thread-safe (the counters); one per player.
#ifndef KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_RECEIVER_H_
#define KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_RECEIVER_H_

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "integrations/librcsc/kickoff_features.h"
#include "trainer/predict.h"

namespace kickoff_librcsc {

class ReceiverPredictor {
 public:
  // Larger files are refused unread (a model of the default size is 1.4 MB).
  static constexpr std::uintmax_t kMaxModelBytes = 64u << 20;

  // Off, without a word: no model was asked for.
  ReceiverPredictor() = default;

  // Loads the model at path; on failure writes one line to log and stays off.
  explicit ReceiverPredictor(const std::string& path, std::ostream& log = std::cerr) {
    path_ = path;
    try {
      on_ = Load(path, &why_off_);
    } catch (const std::exception& e) {  // e.g. bad_alloc: predict.h allocates as the file says
      on_ = false;
      why_off_ = path + ": " + e.what();
    } catch (...) {
      on_ = false;
      why_off_ = path + ": unknown error";
    }
    if (!on_) {
      // One write: the players of a team often share one stderr.
      log << ("kickoff: receiver model off: " + why_off_ + "\n") << std::flush;
    }
  }

  ReceiverPredictor(const ReceiverPredictor&) = delete;
  ReceiverPredictor& operator=(const ReceiverPredictor&) = delete;

  bool on() const { return on_; }
  // Why the model is off ("" when on, or when none was asked for).
  const std::string& why_off() const { return why_off_; }
  Level level() const { return level_; }
  const std::string& team() const { return model_.team(); }

  // The probabilities that each teammate of a holder of team `passing`
  // receives, from the world w (kickoff_features.h for the frame rules);
  // nullopt when off, or when the model's output is not finite or its
  // evaluation failed (counted as a failure).
  std::optional<Probabilities> Predict(const WorldSnapshot& w, Team passing) {
    if (!on_) {
      return std::nullopt;
    }
    const auto start = std::chrono::steady_clock::now();
    ComputeFeatures(w, passing, &features_);
    const size_t n = static_cast<size_t>(FeatureCount(level_));
    for (size_t i = 0; i < n; ++i) {
      input_[i] = static_cast<float>(features_[i]);
    }
    Probabilities p{};
    try {
      p = model_.Predict(input_.data());  // allocates its layers' vectors
    } catch (...) {
      p[0] = std::nan("");  // counted as a failure below
    }
    total_seconds_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (double x : p) {
      if (!std::isfinite(x)) {
        ++failures_;
        return std::nullopt;
      }
    }
    ++predictions_;
    return p;
  }

  // The features of the last Predict (all 385; the model read the first
  // FeatureCount(level())).
  const Features& last_features() const { return features_; }

  int64_t predictions() const { return predictions_; }
  int64_t failures() const { return failures_; }
  // Mean wall time of a Predict call (features and network), in microseconds.
  double mean_micros() const {
    const int64_t calls = predictions_ + failures_;
    return calls == 0 ? 0.0 : total_seconds_ * 1e6 / static_cast<double>(calls);
  }

  // One line for the end of a match, e.g. "kickoff: receiver model
  // on (helios.high.model, team helios, level high): 812 predictions,
  // 0 failed, 61.2 us mean" or "kickoff: receiver model off (<why>)".
  std::string SummaryLine() const {
    std::ostringstream out;
    if (!on_) {
      out << "kickoff: receiver model off ("
          << (why_off_.empty() ? std::string("no model given") : why_off_) << ")";
      return out.str();
    }
    char mean[32];
    std::snprintf(mean, sizeof mean, "%.1f", mean_micros());
    out << "kickoff: receiver model on (" << path_ << ", team " << model_.team() << ", level "
        << LevelName(level_) << "): " << predictions_ << " predictions, " << failures_
        << " failed, " << mean << " us mean";
    return out.str();
  }

 private:
  // Checks the file and its header before predict.h reads it, so that a
  // damaged file cannot make it allocate more than the file could fill.
  bool Load(const std::string& path, std::string* why) {
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(st)) {
      *why = path + ": cannot open (no such file)";
      return false;
    }
    if (!std::filesystem::is_regular_file(st)) {  // a FIFO would stall the player
      *why = path + ": not a regular file";
      return false;
    }
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (ec || bytes > kMaxModelBytes) {
      *why = path + ": " + (ec ? "cannot read its size" : "larger than 64 MiB");
      return false;
    }
    if (!CheckHeader(path, bytes, why)) {
      return false;
    }
    if (!model_.Load(path, why)) {
      return false;
    }
    if (model_.inputs() != FeatureCount(level_)) {
      *why = path + ": level " + LevelName(level_) + " needs " +
             std::to_string(FeatureCount(level_)) + " inputs, the model has " +
             std::to_string(model_.inputs());
      return false;
    }
    return true;
  }

  // The level line names a level, and the sizes line's weights (each at
  // least two characters of text) fit in the file's bytes.
  bool CheckHeader(const std::string& path, std::uintmax_t bytes, std::string* why) {
    std::ifstream in(path);
    std::string magic, version, team_word, team, level_word, level, sizes_word, sizes_line;
    if (!(in >> magic >> version >> team_word >> team >> level_word >> level >> sizes_word) ||
        magic != "kickoff-receiver-model" || level_word != "level" || sizes_word != "sizes") {
      *why = path + ": not a kickoff receiver model (bad header)";
      return false;
    }
    const std::optional<Level> l = ParseLevel(level);
    if (!l) {
      *why = path + ": unknown level \"" + level + "\" (low, mid or high)";
      return false;
    }
    level_ = *l;
    std::getline(in, sizes_line);
    std::istringstream sizes_in(sizes_line);
    std::uintmax_t numbers = 0, previous = 0;
    for (long long s; sizes_in >> s;) {
      if (s <= 0 || s > (1 << 20)) {
        *why = path + ": bad layer size " + std::to_string(s);
        return false;
      }
      const auto size = static_cast<std::uintmax_t>(s);
      numbers += size + (previous == 0 ? size : previous * size);  // mean+scale / weights+bias
      previous = size;
    }
    if (numbers > bytes / 2) {
      *why = path + ": its sizes need more numbers than the file holds";
      return false;
    }
    return true;
  }

  std::string path_, why_off_;
  bool on_ = false;
  Level level_ = Level::kHigh;
  kickoff_predict::Model model_;
  Features features_{};
  std::array<float, kHighFeatureCount> input_{};
  int64_t predictions_ = 0, failures_ = 0;
  double total_seconds_ = 0;
};

}  // namespace kickoff_librcsc

#endif  // KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_RECEIVER_H_
