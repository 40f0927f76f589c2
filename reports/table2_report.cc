// `kickoff report table2`: the receiver network's accuracy per team and
// level (reports/report_command.h).
#include <algorithm>
#include <map>

#include "client/routes.h"
#include "core/batch_spec.h"
#include "core/exit_code.h"
#include "core/printable.h"
#include "reports/report_command.h"

namespace kickoff::reports {

namespace {

const char* const kLevels[] = {"low", "mid", "high"};
const char* const kBaselines[] = {"most_frequent", "nearest_teammate", "holder"};

// A row of the table: a team's models of one sampling, the newest per level
// (the answer is oldest first).
struct Table2Row {
  std::string team;
  Sampling sampling = Sampling::kPass;
  std::map<std::string, const msg::ModelListed*> by_level;

  // The model whose samples and baselines the row shows: the highest level
  // trained (the levels share their samples and test rows).
  const msg::ModelListed& Reference() const {
    for (const char* level : {"high", "mid", "low"}) {
      if (auto it = by_level.find(level); it != by_level.end()) {
        return *it->second;
      }
    }
    return *by_level.begin()->second;
  }
};

std::vector<Table2Row> RowsOf(const msg::ModelList& models) {
  std::vector<Table2Row> rows;
  for (const msg::ModelListed& m : models.models) {
    auto it = std::find_if(rows.begin(), rows.end(), [&](const Table2Row& r) {
      return r.team == m.team && r.sampling == m.sampling;
    });
    if (it == rows.end()) {
      it = rows.insert(rows.end(), {m.team, m.sampling, {}});
    }
    it->by_level[std::string(Name(m.level))] = &m;
  }
  // Teams in the order they first appear, pass before possession.
  std::map<std::string, size_t> first;
  for (const Table2Row& row : rows) {
    first.emplace(row.team, first.size());
  }
  std::stable_sort(rows.begin(), rows.end(), [&](const Table2Row& a, const Table2Row& b) {
    return std::pair(first[a.team], a.sampling) < std::pair(first[b.team], b.sampling);
  });
  return rows;
}

std::string Pair(double top1, double top2) { return Fixed(top1, 3) + " / " + Fixed(top2, 3); }

// "3003 (57.8)": samples used, and per match before the cap when known.
std::string SamplesCell(const msg::ModelListed& m) {
  return std::to_string(m.samples) +
         (m.samples_per_match ? " (" + Fixed(*m.samples_per_match, 1) + ")" : "");
}

std::string BaselineCell(const msg::ModelListed& m, const char* name, Sampling sampling) {
  if (std::string(name) == "holder" && sampling != Sampling::kPossession) {
    return "-";  // a pass's receiver is never its passer
  }
  auto it = m.baselines.find(name);
  return it == m.baselines.end() ? "-" : Pair(it->second.first, it->second.second);
}

}  // namespace

Report Table2Report(const msg::ModelList& models) {
  Report r;
  r.title = "Table 2: receiver prediction, top-1 / top-2 accuracy on held-out matches";
  r.text_when_empty = "no trained models yet";
  View view{{"team", "sampling", "samples (per match)", "low (92)", "mid (352)", "high (385)"}, {}};
  View baselines{{"baselines", "sampling", "most frequent", "nearest team-mate", "holder"}, {}};
  r.data.keys = {"team",
                 "sampling",
                 "level",
                 "top1",
                 "top2",
                 "samples",
                 "samples_per_match",
                 "test_samples",
                 "most_frequent_top1",
                 "most_frequent_top2",
                 "nearest_teammate_top1",
                 "nearest_teammate_top2",
                 "holder_top1",
                 "holder_top2",
                 "batch",
                 "task"};
  for (const Table2Row& row : RowsOf(models)) {
    const msg::ModelListed& ref = row.Reference();
    std::vector<std::string> cells = {row.team, std::string(Name(row.sampling)), SamplesCell(ref)};
    for (const char* level : kLevels) {
      auto it = row.by_level.find(level);
      cells.push_back(it == row.by_level.end() ? "-" : Pair(it->second->top1, it->second->top2));
      if (it == row.by_level.end()) {
        continue;
      }
      const msg::ModelListed& m = *it->second;
      std::vector<nlohmann::json> data = {
          row.team, std::string(Name(row.sampling)), level, m.top1, m.top2, m.samples};
      data.push_back(m.samples_per_match ? nlohmann::json(*m.samples_per_match) : nlohmann::json());
      data.push_back(m.test_samples.value_or(0));
      for (const char* b : kBaselines) {
        auto bl = m.baselines.find(b);
        data.push_back(bl == m.baselines.end() ? nlohmann::json()
                                               : nlohmann::json(bl->second.first));
        data.push_back(bl == m.baselines.end() ? nlohmann::json()
                                               : nlohmann::json(bl->second.second));
      }
      data.push_back(m.batch);
      data.push_back(m.task);
      r.data.rows.push_back(std::move(data));
    }
    view.rows.push_back(std::move(cells));
    std::vector<std::string> base = {row.team, std::string(Name(row.sampling))};
    for (const char* b : kBaselines) {
      base.push_back(BaselineCell(ref, b, row.sampling));
    }
    if (!ref.baselines.empty()) {
      baselines.rows.push_back(std::move(base));
    }
  }
  r.views.push_back(std::move(view));
  if (!baselines.rows.empty()) {
    r.views.push_back(std::move(baselines));
  }
  r.notes = {
      "Each level: top-1 / top-2 of the newest model of the team, sampling and level; samples "
      "in its dataset (per match of the team, before the cap).",
      "Baselines, on the same test rows: the most frequent receiver of the training rows; the "
      "team-mate nearest the ball (not the passer); the holder itself, then the nearest.",
      "pass: the passer's last kick before a team-mate's touch. possession: every play_on cycle "
      "the team holds the ball, labelled with its next holder, itself included."};
  return r;
}

int ReportTable2(client::CoordinatorApi& api, const std::vector<std::string>& batches,
                 const std::string& team, const std::string& format, std::ostream& out,
                 std::ostream& err) {
  const Result<Format> f = ParseFormat(format);
  if (!f.ok()) {
    err << "kickoff report table2: " << Printable(f.status().message()) << "\n";
    return 2;
  }
  client::routes::ModelQuery q;
  q.batches = batches;
  if (!team.empty()) {
    q.team = team;
  }
  Result<msg::ModelList> r = api.Models(q);
  if (!r.ok()) {
    err << "kickoff report table2: " << PrintableLines(r.status().message()) << "\n";
    return ExitCodeFor(r.status());
  }
  out << Render(Table2Report(*r), *f);
  return 0;
}

}  // namespace kickoff::reports
