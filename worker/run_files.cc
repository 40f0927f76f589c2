#include "worker/run_files.h"

#include <sys/stat.h>
#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "core/sha256.h"

namespace kickoff::worker {

namespace fs = std::filesystem;

Result<std::string> ProgramHash(const std::string& path) {
  static std::mutex mu;
  static std::map<std::string, std::pair<std::string, std::string>>
      cache;  // path -> (stamp, sha256)
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return Status::NotFound(path + ": cannot stat");
  }
  const std::string stamp = std::to_string(st.st_size) + "/" + std::to_string(st.st_mtim.tv_sec) +
                            "." + std::to_string(st.st_mtim.tv_nsec) + "/" +
                            std::to_string(st.st_ino);
  {
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = cache.find(path); it != cache.end() && it->second.first == stamp) {
      return it->second.second;
    }
  }
  KICKOFF_ASSIGN_OR_RETURN(FileDigest d, Sha256File(path));
  std::lock_guard<std::mutex> lock(mu);
  cache[path] = {stamp, d.sha256};
  return d.sha256;
}

std::string ReadTail(const std::string& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return {};
  }
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  std::streamoff start = size > static_cast<std::streamoff>(max_bytes)
                             ? size - static_cast<std::streamoff>(max_bytes)
                             : 0;
  in.seekg(start);
  std::string s(static_cast<size_t>(size - start), '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

int64_t FileSize(const std::string& path) {
  std::error_code ec;
  auto n = fs::file_size(path, ec);
  return ec ? -1 : static_cast<int64_t>(n);
}

std::string FindLog(const std::string& dir, const std::string& ext) {
  std::string renamed, incomplete;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string name = e.path().filename().string();
    bool match = name.size() > ext.size() &&
                 (name.compare(name.size() - ext.size(), ext.size(), ext) == 0 ||
                  (name.size() > ext.size() + 3 &&
                   name.compare(name.size() - ext.size() - 3, ext.size() + 3, ext + ".gz") == 0));
    if (!match) {
      continue;
    }
    (name.rfind("incomplete", 0) == 0 ? incomplete : renamed) = e.path().string();
  }
  return renamed.empty() ? incomplete : renamed;
}

Status GzipTo(const std::string& src, const std::string& dst) {
  if (src.size() > 3 && src.compare(src.size() - 3, 3, ".gz") == 0) {
    std::error_code ec;
    fs::copy_file(src, dst, fs::copy_options::overwrite_existing, ec);
    return ec ? Status::IoError(dst + ": " + ec.message()) : Status::Ok();
  }
  std::FILE* in = std::fopen(src.c_str(), "rb");
  if (in == nullptr) {
    return Status::NotFound(src + ": cannot open");
  }
  gzFile out = gzopen(dst.c_str(), "wb1");  // fast: this is on the path to the result
  if (out == nullptr) {
    std::fclose(in);
    return Status::IoError(dst + ": cannot create");
  }
  char buf[1 << 16];
  size_t n;
  bool ok = true;
  while ((n = std::fread(buf, 1, sizeof buf, in)) > 0) {
    if (gzwrite(out, buf, static_cast<unsigned>(n)) != static_cast<int>(n)) {
      ok = false;
      break;
    }
  }
  std::fclose(in);
  if (gzclose(out) != Z_OK || !ok) {
    return Status::IoError(dst + ": write failed (disk full?)");
  }
  return Status::Ok();
}

std::optional<std::pair<int, int>> CsvScore(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.rfind("time,", 0) != 0) {
      last = line;
    }
  }
  if (last.empty()) {
    return std::nullopt;
  }
  std::vector<std::string> fields;
  std::stringstream ss(last);
  std::string f;
  while (std::getline(ss, f, ',')) {
    fields.push_back(f);
  }
  if (fields.size() < 7) {
    return std::nullopt;
  }
  try {
    return std::make_pair(std::stoi(fields[5]), std::stoi(fields[6]));
  } catch (...) {
    return std::nullopt;
  }
}

std::vector<std::string> SeedLines(const std::string& out) {
  std::vector<std::string> seeds;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("Seed:") != std::string::npos) {
      seeds.push_back(line);
    }
  }
  return seeds;
}

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

}  // namespace kickoff::worker
