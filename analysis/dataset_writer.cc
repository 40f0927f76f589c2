#include "analysis/dataset_writer.h"

#include <zlib.h>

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
                          bool gzip) {
  return log_id + "." + team + "." + std::string(Name(level)) + (gzip ? ".csv.gz" : ".csv");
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

void AppendShardRow(const std::string& log_id, const PassSample& s, FeatureLevel level,
                    std::string* out) {
  AppendText(log_id, out);
  out->push_back(',');
  AppendInt(s.cycle, out);
  out->push_back(',');
  out->push_back(s.side);
  out->push_back(',');
  AppendText(s.team, out);
  out->push_back(',');
  AppendText(s.opponent, out);
  out->push_back(',');
  AppendInt(s.passer, out);
  out->push_back(',');
  AppendNumber(s.passer_ball_dist, out);
  const int n = FeatureCount(level);
  for (int i = 0; i < n; ++i) {
    out->push_back(',');
    AppendNumber(s.features[static_cast<size_t>(i)], out);
  }
  out->push_back(',');
  AppendInt(s.receiver, out);
  out->push_back(',');
  AppendInt(s.receiver - 1, out);
  out->push_back('\n');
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

Status ShardWriter::Write(const std::string& log_id, const PassSample& s) {
  AppendShardRow(log_id, s, level_, &buf_);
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

class ExtractHandler : public PassDetector {
 public:
  using PassDetector::PassDetector;
  void OnDamage(int64_t line, std::string_view what) override {
    if (damaged_++ == 0) {
      first_damage_ = "line " + std::to_string(line) + ": " + std::string(what);
    }
  }
  int64_t damaged_ = 0;
  std::string first_damage_;
};

}  // namespace

// Long on purpose (about 100 lines): one pass over the log, whose state (the
// detector, the writers opened per team, the counts) the steps share; split,
// each piece would take all of it as arguments.
Result<ExtractResult> ExtractLog(const std::string& log_path, const ExtractOptions& o) {
  ExtractResult res;
  res.log_id = o.log_id.empty() ? LogId(log_path) : o.log_id;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    return Status::IoError(o.out_dir + ": " + ec.message());
  }
  // Writers per team, opened at the team's first sample (the names are known
  // only from the log's team records).
  std::map<std::string, std::vector<std::unique_ptr<ShardWriter>>> writers;
  Status write_status;
  auto open_team = [&](const std::string& team) -> Status {
    auto& ws = writers[team];
    for (FeatureLevel level : o.levels) {
      const std::string path = o.out_dir + "/" + ShardFileName(res.log_id, team, level, o.gzip);
      if (std::error_code exists_ec; !o.force && fs::exists(path, exists_ec)) {
        return Status::AlreadyExists(path + " exists already (from log " + res.log_id +
                                     " or another of that name): not replaced without --force");
      }
      KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<ShardWriter> w,
                               ShardWriter::Create(path, level, o.gzip));
      ws.push_back(std::move(w));
    }
    return Status::Ok();
  };
  auto wanted = [&](const std::string& team) {
    if (o.teams.empty()) {
      return team != "null";
    }
    for (const auto& t : o.teams) {
      if (t == team) {
        return true;
      }
    }
    return false;
  };
  ExtractHandler h([&](const PassSample& s) {
    if (!write_status.ok() || !wanted(s.team)) {
      return;
    }
    if (!writers.count(s.team)) {
      write_status = open_team(s.team);
      if (!write_status.ok()) {
        return;
      }
    }
    for (auto& w : writers[s.team]) {
      write_status = w->Write(res.log_id, s);
      if (!write_status.ok()) {
        return;
      }
    }
  });
  RcgReadOptions ro;
  ro.strict = o.strict;
  KICKOFF_RETURN_IF_ERROR(ReadRcg(log_path, h, ro));
  KICKOFF_RETURN_IF_ERROR(write_status);
  res.left = h.left_name();
  res.right = h.right_name();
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
  for (const auto& t : teams) {
    if (!writers.count(t)) {
      KICKOFF_RETURN_IF_ERROR(
          open_team(t));  // a team without samples still gets its (empty) shards
    }
  }
  for (const auto& t : teams) {
    for (size_t i = 0; i < o.levels.size(); ++i) {
      ShardWriter& w = *writers[t][i];
      if (Status st = w.Finish(); !st.ok()) {
        for (const auto& done : res.shards) {
          fs::remove(done.path, ec);
        }
        return st;
      }
      res.shards.push_back({t, o.levels[i], w.path(), w.samples()});
    }
  }
  res.stats = h.stats();
  res.damaged_lines = h.damaged_;
  res.first_damage = h.first_damage_;
  return res;
}

}  // namespace kickoff::analysis
