// `kickoff report table2`: the receiver network's accuracy per team and
// level (cli/report_command.h).
#include <cstdio>
#include <map>
#include <sstream>

#include "cli/exit_code.h"
#include "cli/report_command.h"
#include "client/routes.h"
#include "core/batch_spec.h"
#include "core/utf8.h"

namespace kickoff::cli {

using nlohmann::json;

namespace {

const char* const kLevels[] = {"low", "mid", "high"};

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

Result<std::string> FormatTable2(const msg::ModelList& models, const std::string& format) {
  if (format != "text" && format != "md" && format != "csv" && format != "json") {
    return kickoff::Status::InvalidArgument("--format: \"" + format +
                                            "\" is not one of text, md, csv, json");
  }
  // team -> level -> the newest model (the answer is oldest first).
  std::map<std::string, std::map<std::string, const msg::ModelListed*>> cells;
  std::vector<std::string> teams;
  for (const msg::ModelListed& m : models.models) {
    if (cells.count(m.team) == 0) {
      teams.push_back(m.team);
    }
    cells[m.team][std::string(Name(m.level))] = &m;
  }
  std::ostringstream o;
  if (format == "json") {
    json rows = json::array();
    for (const auto& team : teams) {
      json row = {{"team", team}};
      for (const char* level : kLevels) {
        if (auto it = cells[team].find(level); it != cells[team].end()) {
          const msg::ModelListed& m = *it->second;
          row[level] = {{"top1", m.top1},       {"top2", m.top2},
                        {"samples", m.samples}, {"test_samples", m.test_samples.value_or(0)},
                        {"batch", m.batch},     {"task", m.task}};
        }
      }
      rows.push_back(row);
    }
    return DumpJson(json{{"table2", rows}}, 2) + "\n";
  }
  if (format == "csv") {
    o << "team,level,top1,top2,samples,test_samples,batch,task\n";
    for (const auto& team : teams) {
      for (const char* level : kLevels) {
        if (auto it = cells[team].find(level); it != cells[team].end()) {
          const msg::ModelListed& m = *it->second;
          o << team << "," << level << "," << Num(m.top1) << "," << Num(m.top2) << "," << m.samples
            << "," << m.test_samples.value_or(0) << "," << m.batch << "," << m.task << "\n";
        }
      }
    }
    return o.str();
  }
  auto cell = [&](const std::string& team, const char* level) -> std::string {
    auto it = cells[team].find(level);
    if (it == cells[team].end()) {
      return "-";
    }
    const msg::ModelListed& m = *it->second;
    return Num(m.top1) + " / " + Num(m.top2) + " (" + std::to_string(m.samples) + ")";
  };
  if (format == "md") {
    o << "| team | low | mid | high |\n|---|---|---|---|\n";
    for (const auto& team : teams) {
      o << "| " << team << " | " << cell(team, "low") << " | " << cell(team, "mid") << " | "
        << cell(team, "high") << " |\n";
    }
    o << "\nEach cell: top-1 / top-2 accuracy on held-out matches (samples in the dataset).\n";
    return o.str();
  }
  if (teams.empty()) {
    return std::string("no trained models yet\n");
  }
  o << "Table 2: receiver prediction, top-1 / top-2 accuracy on held-out matches (samples)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-20s %-24s %-24s %-24s\n", "team", "low (92)", "mid (352)",
                "high (385)");
  o << line;
  for (const auto& team : teams) {
    std::snprintf(line, sizeof line, "%-20s %-24s %-24s %-24s\n", team.c_str(),
                  cell(team, "low").c_str(), cell(team, "mid").c_str(), cell(team, "high").c_str());
    o << line;
  }
  return o.str();
}

int ReportTable2(client::ApiClient& api, const std::vector<std::string>& batches,
                 const std::string& team, const std::string& format, std::ostream& out,
                 std::ostream& err) {
  client::routes::ModelQuery q;
  q.batches = batches;
  if (!team.empty()) {
    q.team = team;
  }
  auto reply = api.Call("GET", client::routes::Models(q));
  Result<msg::ModelList> r = reply.ok() ? msg::ModelList::FromJson(*reply, "the models")
                                        : Result<msg::ModelList>(reply.status());
  if (!r.ok()) {
    err << "kickoff report table2: " << r.status().message() << "\n";
    return ExitCodeFor(r.status());
  }
  auto text = FormatTable2(*r, format);
  if (!text.ok()) {
    err << "kickoff report table2: " << text.status().message() << "\n";
    return 2;
  }
  out << *text;
  return 0;
}

}  // namespace kickoff::cli
