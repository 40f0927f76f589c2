#include "trainer/dataset.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>

#include "analysis/dataset_writer.h"
#include "analysis/line_reader.h"

namespace fs = std::filesystem;

namespace kickoff::trainer {
namespace {

// Splits one CSV line into fields (RFC 4180 quotes; no newlines in fields).
void SplitCsv(const std::string& line, std::vector<std::string_view>* fields,
              std::string* unquoted) {
  fields->clear();
  unquoted->clear();
  unquoted->reserve(line.size());  // never grows past it: the views into it stay valid
  size_t i = 0;
  while (true) {
    if (i < line.size() && line[i] == '"') {
      // Quoted: rebuild into unquoted (reserved to keep views valid).
      const size_t start = unquoted->size();
      ++i;
      while (i < line.size()) {
        if (line[i] == '"' && i + 1 < line.size() && line[i + 1] == '"') {
          unquoted->push_back('"');
          i += 2;
        } else if (line[i] == '"') {
          ++i;
          break;
        } else {
          unquoted->push_back(line[i++]);
        }
      }
      fields->emplace_back(unquoted->data() + start, unquoted->size() - start);
    } else {
      size_t end = line.find(',', i);
      if (end == std::string::npos) {
        end = line.size();
      }
      fields->emplace_back(line.data() + i, end - i);
      i = end;
    }
    if (i >= line.size()) {
      break;
    }
    ++i;  // the comma
  }
}

template <typename T>
bool ParseNumber(std::string_view s, T* out) {
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

Result<std::vector<std::string>> FindShards(const std::string& dir, const std::string& team,
                                            FeatureLevel level, Sampling sampling) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return Status::NotFound(dir + ": no such directory");
  }
  // ".<team>.<level>.csv" or ".<team>.possession.<level>.csv".
  const std::string suffix = analysis::ShardFileName("", team, level, sampling, false);
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.ends_with(suffix) || name.ends_with(suffix + ".gz")) {
      out.push_back(e.path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

Result<Dataset> LoadShards(const std::vector<std::string>& paths, FeatureLevel level) {
  if (paths.empty()) {
    return Status::InvalidArgument("no shards to read");
  }
  Dataset d;
  d.features = FeatureCount(level);
  const std::string header = analysis::ShardHeader(level);
  const size_t columns = 7 + static_cast<size_t>(d.features) + 2;
  std::map<std::string, int> log_index;
  std::vector<std::string_view> fields;
  std::string unquoted;
  unquoted.reserve(1 << 12);
  for (const std::string& path : paths) {
    KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<analysis::LineReader> in,
                             analysis::LineReader::Open(path));
    std::string line;
    bool complete = true;
    if (!in->Next(&line, &complete) || line != header) {
      return Status::InvalidArgument(path + ":1: not a " + std::string(Name(level)) +
                                     " shard (header differs)");
    }
    while (in->Next(&line, &complete)) {
      const std::string where = path + ":" + std::to_string(in->line_number());
      if (!complete) {
        return Status::Corruption(where + ": the file ends in the middle of a row");
      }
      if (line.empty()) {
        continue;
      }
      SplitCsv(line, &fields, &unquoted);
      if (fields.size() != columns) {
        return Status::InvalidArgument(where + ": " + std::to_string(fields.size()) +
                                       " columns, expected " + std::to_string(columns));
      }
      int passer = 0, receiver = 0, label = 0;
      if (!ParseNumber(fields[5], &passer) || !ParseNumber(fields[columns - 2], &receiver) ||
          !ParseNumber(fields[columns - 1], &label) || receiver < 1 || receiver > kClasses ||
          label != receiver - 1 || passer < 1 || passer > kClasses) {
        return Status::InvalidArgument(where + ": bad passer, receiver or label");
      }
      const size_t base = d.x.size();
      d.x.resize(base + static_cast<size_t>(d.features));
      for (int f = 0; f < d.features; ++f) {
        if (!ParseNumber(fields[7 + static_cast<size_t>(f)], &d.x[base + static_cast<size_t>(f)])) {
          return Status::InvalidArgument(where + ": column " + std::to_string(8 + f) +
                                         ": not a number");
        }
      }
      auto [it, added] = log_index.emplace(std::string(fields[0]), static_cast<int>(d.logs.size()));
      if (added) {
        d.logs.emplace_back(fields[0]);
      }
      d.group.push_back(it->second);
      d.passer.push_back(passer);
      d.label.push_back(label);
    }
  }
  return d;
}

void Subsample(Dataset* d, int64_t max_rows, uint64_t seed) {
  if (d->rows() <= max_rows) {
    return;
  }
  std::vector<int64_t> idx(static_cast<size_t>(d->rows()));
  std::iota(idx.begin(), idx.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(idx.begin(), idx.end(), rng);
  idx.resize(static_cast<size_t>(max_rows));
  std::sort(idx.begin(), idx.end());
  Dataset out;
  out.features = d->features;
  out.logs = d->logs;
  out.x.reserve(static_cast<size_t>(max_rows * d->features));
  for (int64_t i : idx) {
    out.x.insert(out.x.end(), d->row(i), d->row(i) + d->features);
    out.label.push_back(d->label[static_cast<size_t>(i)]);
    out.passer.push_back(d->passer[static_cast<size_t>(i)]);
    out.group.push_back(d->group[static_cast<size_t>(i)]);
  }
  *d = std::move(out);
}

Split SplitByMatch(const Dataset& d, double validation_share, double test_share, uint64_t seed) {
  std::vector<int> logs(d.logs.size());
  std::iota(logs.begin(), logs.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(logs.begin(), logs.end(), rng);
  const size_t n = logs.size();
  size_t n_test = static_cast<size_t>(static_cast<double>(n) * test_share + 0.5);
  size_t n_val = static_cast<size_t>(static_cast<double>(n) * validation_share + 0.5);
  if (n >= 3) {
    n_test = std::max<size_t>(n_test, 1);
    n_val = std::max<size_t>(n_val, 1);
    while (n_test + n_val >= n) {  // keep at least one match to train on
      (n_val > 1 ? n_val : n_test) -= 1;
    }
  } else {
    n_test = n_val = 0;
  }
  Split s;
  std::vector<int> part(n, 0);  // 0 train, 1 validation, 2 test
  for (size_t i = 0; i < n; ++i) {
    int which = i < n_test ? 2 : (i < n_test + n_val ? 1 : 0);
    part[static_cast<size_t>(logs[i])] = which;
    (which == 2 ? s.test_logs : which == 1 ? s.validation_logs : s.train_logs).push_back(logs[i]);
  }
  for (int64_t r = 0; r < d.rows(); ++r) {
    const int which = part[static_cast<size_t>(d.group[static_cast<size_t>(r)])];
    (which == 2 ? s.test : which == 1 ? s.validation : s.train).push_back(r);
  }
  return s;
}

}  // namespace kickoff::trainer
