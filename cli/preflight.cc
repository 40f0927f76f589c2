#include "cli/preflight.h"

#include <cstdlib>
#include <filesystem>
#include <set>

#include "core/strict_json.h"
#include "worker/process.h"

namespace kickoff::cli {
namespace {

namespace fs = std::filesystem;

// Problems with the {env:NAME} placeholders of text; true when it can be expanded.
bool CheckEnv(const std::string& text, const std::string& where,
              std::vector<std::string>* problems) {
  bool ok = true;
  for (const std::string& name : EnvPlaceholders(text)) {
    if (std::getenv(name.c_str()) == nullptr) {
      problems->push_back(where + ": {env:" + name + "}: the environment variable " + name +
                          " is not set here");
      ok = false;
    }
  }
  return ok;
}

// text with its {env:NAME} placeholders expanded (the others are per match
// and left as they are); text must have passed CheckEnv.
std::string ExpandEnvOnly(const std::string& text) {
  std::string out = text;
  for (const std::string& name : EnvPlaceholders(text)) {
    const std::string token = "{env:" + name + "}";
    for (size_t at; (at = out.find(token)) != std::string::npos;) {
      out.replace(at, token.size(), std::getenv(name.c_str()));
    }
  }
  return out;
}

void CheckProgram(const std::string& argv0, const std::string& cwd, const std::string& where,
                  std::vector<std::string>* problems) {
  const bool relative = argv0.find('/') != std::string::npos && argv0[0] != '/';
  if (argv0.find('{') != std::string::npos || (relative && cwd.find('{') != std::string::npos)) {
    return;  // a per-match placeholder: known only when the match starts
  }
  Result<std::string> exe = worker::ResolveProgram(argv0, cwd, worker::SelfDirectory());
  if (!exe.ok()) {
    problems->push_back(where + ": " + exe.status().message());
  }
}

void CheckTeam(const TeamSpec& t, size_t index, const std::string& source,
               std::vector<std::string>* problems) {
  const std::string at = source + ": " + JsonPointerAppend("/teams", index);
  for (const auto& [name, value] : t.env) {
    CheckEnv(value, at + "/env/" + name, problems);
  }
  std::string cwd;
  if (!t.working_dir.empty()) {
    if (!CheckEnv(t.working_dir, at + "/working_dir", problems)) {
      return;
    }
    cwd = ExpandEnvOnly(t.working_dir);
    std::error_code ec;
    if (cwd.find('{') == std::string::npos && !fs::is_directory(cwd, ec)) {
      problems->push_back(at + "/working_dir: " + cwd + " is not a directory here");
      return;
    }
  }
  if (CheckEnv(t.argv[0], at + "/argv/0", problems)) {
    CheckProgram(ExpandEnvOnly(t.argv[0]), cwd, at + "/argv/0", problems);
  }
  for (size_t i = 1; i < t.argv.size(); ++i) {
    CheckEnv(t.argv[i], at + "/argv/" + std::to_string(i), problems);
  }
}

}  // namespace

Result<std::string> FindServerProfile(const std::string& batch_path, const BatchSpec& spec,
                                      const std::string& flag) {
  if (!flag.empty()) {
    return flag;
  }
  if (spec.server_profile.empty()) {
    return Status::InvalidArgument(batch_path + ": names no server profile; give --server FILE");
  }
  const std::string file = spec.server_profile + ".json";
  const std::vector<fs::path> candidates = {
      (fs::path(batch_path).parent_path() / ".." / "servers" / file).lexically_normal(),
      fs::path("configs/servers") / file};
  std::string looked;
  for (const fs::path& p : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      return p.string();
    }
    looked += (looked.empty() ? "" : ", ") + p.string();
  }
  return Status::NotFound(batch_path + ": /server/profile: no profile \"" + spec.server_profile +
                          "\": looked for " + looked + " (give --server FILE)");
}

std::vector<std::string> PreflightProblems(const BatchSpec& spec, const TeamRegistry& teams,
                                           const ServerSpec& server,
                                           const std::string& server_source) {
  std::vector<std::string> problems;
  for (const auto& [name, value] : server.env) {
    CheckEnv(value, server_source + ": /env/" + name, &problems);
  }
  if (CheckEnv(server.binary, server_source + ": /binary", &problems)) {
    CheckProgram(ExpandEnvOnly(server.binary), "", server_source + ": /binary", &problems);
  }
  std::set<std::string> playing;
  for (const MatchupSpec& m : spec.matchups) {
    playing.insert(m.left);
    playing.insert(m.right);
  }
  for (size_t i = 0; i < teams.teams().size(); ++i) {
    if (playing.count(teams.teams()[i].name) != 0) {
      CheckTeam(teams.teams()[i], i, teams.source(), &problems);
    }
  }
  return problems;
}

}  // namespace kickoff::cli
