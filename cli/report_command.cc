#include "cli/report_command.h"

#include <cstdio>
#include <map>
#include <sstream>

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

Result<std::string> FormatTable2(const json& models, const std::string& format) {
  if (format != "text" && format != "md" && format != "csv" && format != "json") {
    return kickoff::Status::InvalidArgument("--format: \"" + format + "\" is not one of text, md, csv, json");
  }
  // team -> level -> the newest model's row (the answer is oldest first).
  std::map<std::string, std::map<std::string, json>> cells;
  std::vector<std::string> teams;
  for (const json& m : models["models"]) {
    const std::string team = m.value("team", "");
    if (cells.count(team) == 0) {
      teams.push_back(team);
    }
    cells[team][m.value("level", "")] = m;
  }
  std::ostringstream o;
  if (format == "json") {
    json rows = json::array();
    for (const auto& team : teams) {
      json row = {{"team", team}};
      for (const char* level : kLevels) {
        if (auto it = cells[team].find(level); it != cells[team].end()) {
          const json& mt = it->second["metrics"];
          row[level] = {{"top1", mt.value("top1", 0.0)},
                        {"top2", mt.value("top2", 0.0)},
                        {"samples", it->second.value("samples", 0)},
                        {"test_samples", mt.contains("split") ? mt["split"]["test"].value("samples", 0) : 0},
                        {"batch", it->second.value("batch", 0)},
                        {"task", it->second.value("task", 0)}};
        }
      }
      rows.push_back(row);
    }
    return json{{"table2", rows}}.dump(2) + "\n";
  }
  if (format == "csv") {
    o << "team,level,top1,top2,samples,test_samples,batch,task\n";
    for (const auto& team : teams) {
      for (const char* level : kLevels) {
        if (auto it = cells[team].find(level); it != cells[team].end()) {
          const json& mt = it->second["metrics"];
          o << team << "," << level << "," << Num(mt.value("top1", 0.0)) << "," << Num(mt.value("top2", 0.0)) << ","
            << it->second.value("samples", 0) << ","
            << (mt.contains("split") ? mt["split"]["test"].value("samples", 0) : 0) << ","
            << it->second.value("batch", 0) << "," << it->second.value("task", 0) << "\n";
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
    const json& mt = it->second["metrics"];
    return Num(mt.value("top1", 0.0)) + " / " + Num(mt.value("top2", 0.0)) + " (" +
           std::to_string(it->second.value("samples", 0)) + ")";
  };
  if (format == "md") {
    o << "| team | low | mid | high |\n|---|---|---|---|\n";
    for (const auto& team : teams) {
      o << "| " << team << " | " << cell(team, "low") << " | " << cell(team, "mid") << " | " << cell(team, "high")
        << " |\n";
    }
    o << "\nEach cell: top-1 / top-2 accuracy on held-out matches (samples in the dataset).\n";
    return o.str();
  }
  if (teams.empty()) {
    return std::string("no trained models yet\n");
  }
  o << "Table 2: receiver prediction, top-1 / top-2 accuracy on held-out matches (samples)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-20s %-24s %-24s %-24s\n", "team", "low (92)", "mid (352)", "high (385)");
  o << line;
  for (const auto& team : teams) {
    std::snprintf(line, sizeof line, "%-20s %-24s %-24s %-24s\n", team.c_str(), cell(team, "low").c_str(),
                  cell(team, "mid").c_str(), cell(team, "high").c_str());
    o << line;
  }
  return o.str();
}

int ReportTable2(client::ApiClient& api, const std::vector<std::string>& batches, const std::string& team,
                 const std::string& format, std::ostream& out, std::ostream& err) {
  std::string target = "/v1/models";
  std::string sep = "?";
  if (!batches.empty()) {
    std::string list;
    for (const auto& b : batches) {
      list += (list.empty() ? "" : ",") + b;
    }
    target += sep + "batch=" + client::UrlEncode(list);
    sep = "&";
  }
  if (!team.empty()) {
    target += sep + "team=" + client::UrlEncode(team);
  }
  auto r = api.Call("GET", target);
  if (!r.ok()) {
    err << "kickoff report table2: " << r.status().message() << "\n";
    return r.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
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
