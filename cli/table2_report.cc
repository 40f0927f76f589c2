// `kickoff report table2`: the receiver network's accuracy per team and
// level (cli/report_command.h).
#include <map>

#include "cli/exit_code.h"
#include "cli/report_command.h"
#include "client/routes.h"
#include "core/batch_spec.h"

namespace kickoff::cli {

namespace {

const char* const kLevels[] = {"low", "mid", "high"};

}  // namespace

Report Table2Report(const msg::ModelList& models) {
  // team -> level -> the newest model (the answer is oldest first).
  std::map<std::string, std::map<std::string, const msg::ModelListed*>> cells;
  std::vector<std::string> teams;
  for (const msg::ModelListed& m : models.models) {
    if (cells.count(m.team) == 0) {
      teams.push_back(m.team);
    }
    cells[m.team][std::string(Name(m.level))] = &m;
  }
  Report r;
  r.title = "Table 2: receiver prediction, top-1 / top-2 accuracy on held-out matches (samples)";
  r.text_when_empty = "no trained models yet";
  View view{{"team", "low (92)", "mid (352)", "high (385)"}, {}};
  r.data.keys = {"team", "level", "top1", "top2", "samples", "test_samples", "batch", "task"};
  for (const auto& team : teams) {
    std::vector<std::string> row = {team};
    for (const char* level : kLevels) {
      auto it = cells[team].find(level);
      if (it == cells[team].end()) {
        row.push_back("-");
        continue;
      }
      const msg::ModelListed& m = *it->second;
      row.push_back(Fixed(m.top1, 3) + " / " + Fixed(m.top2, 3) + " (" + std::to_string(m.samples) +
                    ")");
      r.data.rows.push_back(
          {team, level, m.top1, m.top2, m.samples, m.test_samples.value_or(0), m.batch, m.task});
    }
    view.rows.push_back(std::move(row));
  }
  r.views.push_back(std::move(view));
  r.notes = {"Each cell: top-1 / top-2 accuracy on held-out matches (samples in the dataset)."};
  return r;
}

int ReportTable2(client::CoordinatorApi& api, const std::vector<std::string>& batches,
                 const std::string& team, const std::string& format, std::ostream& out,
                 std::ostream& err) {
  const Result<Format> f = ParseFormat(format);
  if (!f.ok()) {
    err << "kickoff report table2: " << f.status().message() << "\n";
    return 2;
  }
  client::routes::ModelQuery q;
  q.batches = batches;
  if (!team.empty()) {
    q.team = team;
  }
  Result<msg::ModelList> r = api.Models(q);
  if (!r.ok()) {
    err << "kickoff report table2: " << r.status().message() << "\n";
    return ExitCodeFor(r.status());
  }
  out << Render(Table2Report(*r), *f);
  return 0;
}

}  // namespace kickoff::cli
