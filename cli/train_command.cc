#include "cli/train_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>

#include "cli/extract_command.h"
#include "core/printable.h"
#include "core/strict_json.h"
#include "trainer/train_job.h"

namespace kickoff::cli {

namespace {

std::string Fixed3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

// A number of the trainer's metrics by its path, read with the strict
// reader; 0 when it is not there.
double MetricAt(const nlohmann::json& metrics, std::initializer_list<const char*> path) {
  Diagnostics ignored("metrics");
  const nlohmann::json* at = &metrics;
  const char* last = nullptr;
  for (const char* key : path) {
    if (last != nullptr) {
      at = ObjectReader(*at, "", ignored).Object(last, false);
      if (at == nullptr) {
        return 0;
      }
    }
    last = key;
  }
  double v = 0;
  ObjectReader(*at, "", ignored).Number(last, &v, false);
  return v;
}

int CodeFor(const kickoff::Status& s) {
  return s.code() == StatusCode::kIoError || s.code() == StatusCode::kResourceExhausted ? 1 : 2;
}

// The test set's figures of a training, and its baselines.
void PrintMetrics(const std::string& lname, const nlohmann::json& j, Sampling sampling,
                  const std::string& model_path, std::ostream& out) {
  auto n = [&](std::initializer_list<const char*> path) {
    return static_cast<long long>(MetricAt(j, path));
  };
  out << lname << ": " << n({"samples"}) << " samples from " << n({"matches"}) << " matches (train "
      << n({"split", "train", "samples"}) << ", validation "
      << n({"split", "validation", "samples"}) << ", test " << n({"split", "test", "samples"})
      << " from " << n({"split", "test", "matches"}) << " held-out matches), best epoch "
      << n({"best_epoch"}) << "; model " << model_path << "\n";
  out << "top-1: " << Fixed3(MetricAt(j, {"top1"})) << "\n";
  out << "top-2: " << Fixed3(MetricAt(j, {"top2"})) << "\n";
  out << "baselines (test): most frequent receiver top-1 "
      << Fixed3(MetricAt(j, {"baselines", "most_frequent", "top1"})) << " top-2 "
      << Fixed3(MetricAt(j, {"baselines", "most_frequent", "top2"})) << "; nearest team-mate top-1 "
      << Fixed3(MetricAt(j, {"baselines", "nearest_teammate", "top1"})) << " top-2 "
      << Fixed3(MetricAt(j, {"baselines", "nearest_teammate", "top2"}));
  if (sampling == Sampling::kPossession) {
    out << "; the holder itself top-1 " << Fixed3(MetricAt(j, {"baselines", "holder", "top1"}))
        << " top-2 (then the nearest) " << Fixed3(MetricAt(j, {"baselines", "holder", "top2"}));
  }
  out << "\n";
}

}  // namespace

int RunTrain(const TrainFlags& flags, std::ostream& out, std::ostream& err) {
  Result<std::vector<FeatureLevel>> levels = ParseLevels(flags.level);
  if (!levels.ok()) {
    err << "kickoff train: " << levels.status().message() << "\n";
    return 2;
  }
  const std::optional<Sampling> sampling = ParseSampling(flags.sampling);
  if (!sampling) {
    err << "kickoff train: --sampling: \"" << flags.sampling
        << "\" is not one of pass, possession\n";
    return 2;
  }
  if (flags.epochs <= 0 || flags.batch <= 0 || flags.patience <= 0 || flags.learning_rate <= 0 ||
      flags.max_samples <= 0) {
    err << "kickoff train: --epochs, --batch, --patience, --learning-rate and --max-samples must "
           "be positive\n";
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(flags.out, ec);
  if (ec) {
    err << "kickoff train: " << flags.out << ": " << ec.message() << "\n";
    return 1;
  }
  for (FeatureLevel level : *levels) {
    const std::string lname(Name(level));
    const std::string stem = trainer::ModelStem(flags.team, level, *sampling);
    Result<std::vector<std::string>> shards =
        trainer::FindShards(flags.data, flags.team, level, *sampling);
    if (!shards.ok()) {
      err << "kickoff train: " << PrintableLines(shards.status().message()) << "\n";
      return 2;
    }
    if (shards->empty()) {
      err << "kickoff train: " << flags.data << ": no " << flags.sampling << " shards of "
          << flags.team << " at level " << lname << " (files *." << stem << ".csv or .csv.gz)\n";
      return 2;
    }
    trainer::TrainJob job;
    job.team = flags.team;
    job.level = level;
    job.sampling = *sampling;
    job.shards = *shards;
    job.config.hidden = flags.hidden;
    job.config.epochs = flags.epochs;
    job.config.batch_size = flags.batch;
    job.config.patience = flags.patience;
    job.config.learning_rate = flags.learning_rate;
    job.config.seed = flags.seed;
    job.max_samples = flags.max_samples;
    const std::string base = flags.out + "/" + stem;
    job.model_path = base + ".model";
    out << lname << ": " << shards->size() << " shards of " << flags.team << std::endl;
    Result<nlohmann::json> m = trainer::TrainLevel(job, [&](const trainer::EpochStats& e) {
      out << lname << " epoch " << e.epoch << "/" << flags.epochs << ": train loss "
          << Fixed3(e.train_loss) << ", validation loss " << Fixed3(e.validation_loss) << ", top-1 "
          << Fixed3(e.validation_top1) << ", top-2 " << Fixed3(e.validation_top2) << std::endl;
    });
    if (!m.ok()) {
      err << "kickoff train: " << lname << ": " << PrintableLines(m.status().message()) << "\n";
      return CodeFor(m.status());
    }
    const auto& j = *m;
    std::ofstream(base + ".metrics.json") << j.dump(2) << "\n";
    PrintMetrics(lname, j, *sampling, job.model_path, out);
  }
  return 0;
}

}  // namespace kickoff::cli
