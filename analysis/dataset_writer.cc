#include "analysis/dataset_writer.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include "analysis/rcg_reader.h"

namespace fs = std::filesystem;

namespace kickoff::analysis {
namespace {

constexpr size_t kFlushBytes = 1 << 16;

void AppendNumber(double v, std::string* out) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  (void)ec;
  char* last = end;
  while (last > buf && last[-1] == '0') {
    --last;
  }
  if (last > buf && last[-1] == '.') {
    --last;
  }
  if (last - buf == 2 && buf[0] == '-' && buf[1] == '0') {  // "-0.000000" -> "0"
    out->push_back('0');
    return;
  }
  out->append(buf, last);
}

void AppendInt(int64_t v, std::string* out) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  out->append(buf, end);
}

// RFC 4180 quoting for a text field.
void AppendText(const std::string& s, std::string* out) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) {
    out->append(s);
    return;
  }
  out->push_back('"');
  for (char c : s) {
    if (c == '"') {
      out->push_back('"');
    }
    out->push_back(c);
  }
  out->push_back('"');
}

}  // namespace

std::string LogId(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  for (const char* ext : {".gz", ".rcg"}) {
    const std::string e = ext;
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) {
      name.resize(name.size() - e.size());
    }
  }
  return name;
}

std::string ShardFileName(const std::string& log_id, const std::string& team, FeatureLevel level,
                          Sampling sampling, bool gzip) {
  const std::string mode = sampling == Sampling::kPass ? "" : std::string(Name(sampling)) + ".";
  return log_id + "." + team + "." + mode + std::string(Name(level)) + (gzip ? ".csv.gz" : ".csv");
}

std::string ShardHeader(FeatureLevel level) {
  std::string h = "log,cycle,side,team,opponent,passer,passer_ball_dist";
  const auto& names = FeatureNames();
  for (int i = 0; i < FeatureCount(level); ++i) {
    h += ',';
    h += names[static_cast<size_t>(i)];
  }
  h += ",receiver,label";
  return h;
}

void FormatSampleRow(const std::string& log_id, const PassSample& s, FeatureLevel up_to,
                     SampleRow* row) {
  std::string& out = row->text;
  out.clear();
  AppendText(log_id, &out);
  out.push_back(',');
  AppendInt(s.cycle, &out);
  out.push_back(',');
  out.push_back(s.side);
  out.push_back(',');
  AppendText(s.team, &out);
  out.push_back(',');
  AppendText(s.opponent, &out);
  out.push_back(',');
  AppendInt(s.passer, &out);
  out.push_back(',');
  AppendNumber(s.passer_ball_dist, &out);
  int from = 0;
  for (FeatureLevel level : {FeatureLevel::kLow, FeatureLevel::kMid, FeatureLevel::kHigh}) {
    if (level > up_to) {
      row->end[static_cast<size_t>(level)] = out.size();  // not formatted: not to be used
      continue;
    }
    for (int i = from; i < FeatureCount(level); ++i) {
      out.push_back(',');
      AppendNumber(s.features[static_cast<size_t>(i)], &out);
    }
    from = FeatureCount(level);
    row->end[static_cast<size_t>(level)] = out.size();
  }
  row->tail.clear();
  row->tail.push_back(',');
  AppendInt(s.receiver, &row->tail);
  row->tail.push_back(',');
  AppendInt(s.receiver - 1, &row->tail);
  row->tail.push_back('\n');
}

void AppendShardRow(const std::string& log_id, const PassSample& s, FeatureLevel level,
                    std::string* out) {
  SampleRow row;
  FormatSampleRow(log_id, s, level, &row);
  out->append(row.Features(level)).append(row.tail);
}

Result<std::unique_ptr<ShardWriter>> ShardWriter::Create(const std::string& path,
                                                         FeatureLevel level, bool gzip) {
  std::unique_ptr<ShardWriter> w(new ShardWriter(path, level, gzip));
  const std::string part = path + ".part";
  w->file_ = gzip ? static_cast<void*>(gzopen(part.c_str(), "wb6"))
                  : static_cast<void*>(std::fopen(part.c_str(), "wb"));
  if (w->file_ == nullptr) {
    return Status::IoError(part + ": cannot create: " + std::strerror(errno));
  }
  w->buf_ = ShardHeader(level);
  w->buf_ += '\n';
  return w;
}

ShardWriter::~ShardWriter() {
  if (file_ != nullptr) {
    if (gzip_) {
      gzclose(static_cast<gzFile>(file_));
    } else {
      std::fclose(static_cast<FILE*>(file_));
    }
  }
  if (!finished_) {
    std::error_code ec;
    fs::remove(path_ + ".part", ec);
  }
}

Status ShardWriter::Flush() {
  if (buf_.empty()) {
    return Status::Ok();
  }
  bool ok;
  if (gzip_) {
    ok = gzwrite(static_cast<gzFile>(file_), buf_.data(), static_cast<unsigned>(buf_.size())) ==
         static_cast<int>(buf_.size());
  } else {
    ok = std::fwrite(buf_.data(), 1, buf_.size(), static_cast<FILE*>(file_)) == buf_.size();
  }
  buf_.clear();
  return ok ? Status::Ok()
            : Status::IoError(path_ + ".part: write failed: " + std::strerror(errno));
}

Status ShardWriter::Write(const SampleRow& row) {
  buf_.append(row.Features(level_)).append(row.tail);
  ++samples_;
  return buf_.size() >= kFlushBytes ? Flush() : Status::Ok();
}

Status ShardWriter::Finish() {
  KICKOFF_RETURN_IF_ERROR(Flush());
  int rc = gzip_ ? gzclose(static_cast<gzFile>(file_)) : std::fclose(static_cast<FILE*>(file_));
  file_ = nullptr;
  if (rc != 0) {
    return Status::IoError(path_ + ".part: close failed: " + std::strerror(errno));
  }
  std::error_code ec;
  fs::rename(path_ + ".part", path_, ec);
  if (ec) {
    return Status::IoError(path_ + ": " + ec.message());
  }
  finished_ = true;
  return Status::Ok();
}

namespace {

// Forwards one read of a log to the samplers asked for, and counts its
// damaged lines.
class Samplers : public RcgHandler {
 public:
  void Add(RcgHandler* h) { handlers_.push_back(h); }
  void OnServerParam(const std::map<std::string, std::string>& params) override {
    for (RcgHandler* h : handlers_) {
      h->OnServerParam(params);
    }
  }
  void OnPlayerType(int id, const std::map<std::string, std::string>& params) override {
    for (RcgHandler* h : handlers_) {
      h->OnPlayerType(id, params);
    }
  }
  void OnShow(const RcgShow& show) override {
    for (RcgHandler* h : handlers_) {
      h->OnShow(show);
    }
  }
  void OnPlayMode(int time, std::string_view mode) override {
    for (RcgHandler* h : handlers_) {
      h->OnPlayMode(time, mode);
    }
  }
  void OnTeam(const RcgTeam& team) override {
    log_.OnTeam(team);
    for (RcgHandler* h : handlers_) {
      h->OnTeam(team);
    }
  }
  void OnDamage(int64_t line, std::string_view what) override {
    if (damaged_++ == 0) {
      first_damage_ = "line " + std::to_string(line) + ": " + std::string(what);
    }
  }
  const LogContext& log() const { return log_; }
  int64_t damaged() const { return damaged_; }
  const std::string& first_damage() const { return first_damage_; }

 private:
  std::vector<RcgHandler*> handlers_;
  LogContext log_;
  int64_t damaged_ = 0;
  std::string first_damage_;
};

// The shards of one extraction: per team, a writer per sampling and level
// (index sampling * levels + level), opened at the team's first sample, as
// the names are known only from the log's team records.
class ShardSet {
 public:
  ShardSet(const ExtractOptions& o, std::string log_id)
      : o_(o),
        log_id_(std::move(log_id)),
        top_(o.levels.empty() ? FeatureLevel::kLow
                              : *std::max_element(o.levels.begin(), o.levels.end())) {}

  // Writes s to the shards of its team and of the sampling o.sampling[si];
  // the first error stops every later write and is status().
  void Write(size_t si, const PassSample& s) {
    if (!status_.ok() || !Wanted(s.team)) {
      return;
    }
    if (!writers_.count(s.team) && !(status_ = Open(s.team)).ok()) {
      return;
    }
    FormatSampleRow(log_id_, s, top_, &row_);  // once for every level
    const size_t n = o_.levels.size();
    for (size_t li = 0; li < n && status_.ok(); ++li) {
      status_ = writers_[s.team][si * n + li]->Write(row_);
    }
  }
  const Status& status() const { return status_; }

  // Finishes the shards of teams (a team without samples gets empty ones);
  // on an error, the shards finished already are removed.
  Result<std::vector<ShardInfo>> Finish(const std::vector<std::string>& teams) {
    std::vector<ShardInfo> done;
    for (const auto& t : teams) {
      if (!writers_.count(t)) {
        KICKOFF_RETURN_IF_ERROR(Open(t));
      }
      for (size_t i = 0; i < writers_[t].size(); ++i) {
        ShardWriter& w = *writers_[t][i];
        if (Status st = w.Finish(); !st.ok()) {
          std::error_code ec;
          for (const auto& d : done) {
            fs::remove(d.path, ec);
          }
          return st;
        }
        const size_t n = o_.levels.size();
        done.push_back({t, o_.sampling[i / n], o_.levels[i % n], w.path(), w.samples()});
      }
    }
    return done;
  }

 private:
  bool Wanted(const std::string& team) const {
    if (o_.teams.empty()) {
      return team != "null";
    }
    return std::find(o_.teams.begin(), o_.teams.end(), team) != o_.teams.end();
  }

  Status Open(const std::string& team) {
    auto& ws = writers_[team];
    for (Sampling sampling : o_.sampling) {
      for (FeatureLevel level : o_.levels) {
        const std::string path =
            o_.out_dir + "/" + ShardFileName(log_id_, team, level, sampling, o_.gzip);
        if (std::error_code ec; !o_.force && fs::exists(path, ec)) {
          return Status::AlreadyExists(path + " exists already (from log " + log_id_ +
                                       " or another of that name): not replaced without --force");
        }
        KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<ShardWriter> w,
                                 ShardWriter::Create(path, level, o_.gzip));
        ws.push_back(std::move(w));
      }
    }
    return Status::Ok();
  }

  const ExtractOptions& o_;
  const std::string log_id_;
  const FeatureLevel top_;  // the highest level asked
  std::map<std::string, std::vector<std::unique_ptr<ShardWriter>>> writers_;
  Status status_;
  SampleRow row_;
};

Status CheckSampling(const std::vector<Sampling>& sampling) {
  if (sampling.empty()) {
    return Status::InvalidArgument("no sampling asked (pass, possession)");
  }
  for (size_t i = 0; i < sampling.size(); ++i) {
    if (std::find(sampling.begin(), sampling.begin() + static_cast<std::ptrdiff_t>(i),
                  sampling[i]) != sampling.begin() + static_cast<std::ptrdiff_t>(i)) {
      return Status::InvalidArgument("sampling " + std::string(Name(sampling[i])) + " asked twice");
    }
  }
  return Status::Ok();
}

}  // namespace

Result<ExtractResult> ExtractLog(const std::string& log_path, const ExtractOptions& o) {
  KICKOFF_RETURN_IF_ERROR(CheckSampling(o.sampling));
  ExtractResult res;
  res.log_id = o.log_id.empty() ? LogId(log_path) : o.log_id;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    return Status::IoError(o.out_dir + ": " + ec.message());
  }
  ShardSet shards(o, res.log_id);
  std::optional<PassDetector> pass;
  std::optional<PossessionDetector> possession;
  Samplers samplers;
  for (size_t si = 0; si < o.sampling.size(); ++si) {
    auto sink = [&shards, si](const PassSample& s) { shards.Write(si, s); };
    if (o.sampling[si] == Sampling::kPass) {
      samplers.Add(&pass.emplace(sink));
    } else {
      samplers.Add(&possession.emplace(sink));
    }
  }
  RcgReadOptions ro;
  ro.strict = o.strict;
  KICKOFF_RETURN_IF_ERROR(ReadRcg(log_path, samplers, ro));
  KICKOFF_RETURN_IF_ERROR(shards.status());
  res.left = samplers.log().left();
  res.right = samplers.log().right();
  std::vector<std::string> teams = o.teams;
  if (teams.empty()) {
    for (const auto& t : {res.left, res.right}) {
      if (t != "null") {
        teams.push_back(t);
      }
    }
  }
  for (const auto& t : teams) {
    if (t != res.left && t != res.right) {
      return Status::InvalidArgument(log_path + ": team " + t +
                                     " does not play in this log (left " + res.left + ", right " +
                                     res.right + ")");
    }
  }
  KICKOFF_ASSIGN_OR_RETURN(res.shards, shards.Finish(teams));
  if (pass) {
    res.stats = pass->stats();
  }
  if (possession) {
    res.possession = possession->stats();
  }
  res.damaged_lines = samplers.damaged();
  res.first_damage = samplers.first_damage();
  return res;
}

}  // namespace kickoff::analysis
