#include "trainer/train_job.h"

#include <algorithm>
#include <filesystem>

namespace kickoff::trainer {

using nlohmann::json;

std::string ModelStem(const std::string& team, FeatureLevel level, Sampling sampling) {
  return team + (sampling == Sampling::kPass ? "" : "." + std::string(Name(sampling))) + "." +
         std::string(Name(level));
}

Result<json> TrainLevel(const TrainJob& job,
                        const std::function<void(const EpochStats&)>& progress) {
  // Read in name order, so that the split depends on the shards and the
  // seed, not on the order in which they were produced or listed.
  std::vector<std::string> shards = job.shards;
  std::sort(shards.begin(), shards.end(), [](const std::string& a, const std::string& b) {
    return std::filesystem::path(a).filename() < std::filesystem::path(b).filename();
  });
  KICKOFF_ASSIGN_OR_RETURN(Dataset d, LoadShards(shards, job.level));
  const int64_t available = d.rows();
  // A shard per match of the team (one without samples too).
  const size_t shard_matches = std::max<size_t>(shards.size(), 1);
  Subsample(&d, job.max_samples, job.config.seed);
  if (d.logs.size() < 3) {
    return Status::InvalidArgument("only " + std::to_string(d.logs.size()) +
                                   " matches: a split by match needs at least 3");
  }
  Split split = SplitByMatch(d, job.validation_share, job.test_share, job.config.seed);
  Mlp model;
  KICKOFF_ASSIGN_OR_RETURN(TrainReport rep, Train(d, split, job.config, &model, progress));
  KICKOFF_RETURN_IF_ERROR(model.Save(job.model_path, std::string(Name(job.level)), job.team));
  const Baselines base = EvaluateBaselines(d, split.train, split.test);
  json curve = json::array();
  for (const EpochStats& e : rep.curve) {
    curve.push_back({{"epoch", e.epoch},
                     {"train_loss", e.train_loss},
                     {"validation_loss", e.validation_loss},
                     {"validation_top1", e.validation_top1},
                     {"validation_top2", e.validation_top2}});
  }
  json confusion = json::array();
  for (const auto& row : rep.test.confusion) {
    confusion.push_back(json(row));
  }
  return json{
      {"team", job.team},
      {"level", std::string(Name(job.level))},
      {"sampling", std::string(Name(job.sampling))},
      {"features", d.features},
      {"samples", d.rows()},
      {"samples_available", available},
      {"samples_per_match", static_cast<double>(available) / static_cast<double>(shard_matches)},
      {"matches", d.logs.size()},
      {"split",
       {{"train", {{"samples", split.train.size()}, {"matches", split.train_logs.size()}}},
        {"validation",
         {{"samples", split.validation.size()}, {"matches", split.validation_logs.size()}}},
        {"test", {{"samples", split.test.size()}, {"matches", split.test_logs.size()}}}}},
      {"best_epoch", rep.best_epoch},
      {"epochs_run", rep.curve.size()},
      {"top1", rep.test.top1},
      {"top2", rep.test.top2},
      {"test_loss", rep.test.loss},
      {"validation_top1", rep.validation.top1},
      {"validation_top2", rep.validation.top2},
      {"baselines",
       {{"most_frequent", {{"top1", base.most_frequent_top1}, {"top2", base.most_frequent_top2}}},
        {"nearest_teammate", {{"top1", base.nearest_top1}, {"top2", base.nearest_top2}}},
        {"holder", {{"top1", base.holder_top1}, {"top2", base.holder_top2}}}}},
      {"confusion", confusion},
      {"curve", curve},
      {"config",
       {{"hidden", job.config.hidden},
        {"epochs", job.config.epochs},
        {"batch_size", job.config.batch_size},
        {"learning_rate", job.config.learning_rate},
        {"patience", job.config.patience},
        {"seed", job.config.seed},
        {"max_samples", job.max_samples}}}};
}

}  // namespace kickoff::trainer
