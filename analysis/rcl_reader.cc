#include "analysis/rcl_reader.h"

#include <charconv>

#include "analysis/line_reader.h"
#include "core/sexp.h"

namespace kickoff::analysis {
namespace {

bool ToInt(std::string_view s, int* out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && p == s.data() + s.size();
}

}  // namespace

bool ParseRclLine(std::string_view line, RclHandler& h, std::string* what) {
  if (line.empty()) {
    return true;
  }
  const size_t tab = line.find('\t');
  const size_t comma = line.find(',');
  int time = 0, stoppage = 0;
  if (tab == std::string_view::npos || comma == std::string_view::npos || comma > tab ||
      !ToInt(line.substr(0, comma), &time) ||
      !ToInt(line.substr(comma + 1, tab - comma - 1), &stoppage)) {
    *what = "expected 'TIME,STOPPAGE<TAB>...'";
    return false;
  }
  std::string_view text = line.substr(tab + 1);
  if (text.rfind("Recv ", 0) == 0) {
    const size_t colon = text.find(": ");
    if (colon == std::string_view::npos) {
      *what = "Recv without ': '";
      return false;
    }
    std::string_view sender = text.substr(5, colon - 5);
    RclRecv r;
    r.time = time;
    r.stoppage = stoppage;
    r.message = text.substr(colon + 2);
    if (sender == "Coach") {
      r.coach = true;
    } else {
      const size_t us = sender.rfind('_');
      if (us == std::string_view::npos || us == 0) {
        *what = "sender '" + std::string(sender) + "' is not TEAM_UNUM";
        return false;
      }
      r.team = sender.substr(0, us);
      std::string_view tail = sender.substr(us + 1);
      if (tail == "Coach") {
        r.coach = true;
      } else if (!ToInt(tail, &r.unum) || r.unum < 1 || r.unum > 11) {
        *what = "sender '" + std::string(sender) + "' has no player number";
        return false;
      }
    }
    h.OnRecv(r);
    return true;
  }
  if (text.rfind("(referee ", 0) == 0 && text.back() == ')') {
    h.OnReferee(time, stoppage, text.substr(9, text.size() - 10));
    return true;
  }
  return true;  // CYCLE_TIMES and profile lines (log_times, profile) are not modelled
}

std::vector<RclCommand> ParseRclCommands(std::string_view message) {
  std::vector<RclCommand> out;
  SexpCursor c(message);
  while (c.Open()) {
    RclCommand cmd;
    if (!c.Atom(&cmd.name)) {
      break;
    }
    while (!c.PeekClose() && !c.AtEnd()) {
      double v;
      if (c.Number(&v)) {
        cmd.args.push_back(v);
      } else if (!c.Skip()) {
        return out;
      }
    }
    if (!c.Close()) {
      break;
    }
    out.push_back(std::move(cmd));
  }
  return out;
}

Status ReadRcl(const std::string& path, RclHandler& handler, const RcgReadOptions& options) {
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<LineReader> in, LineReader::Open(path));
  std::string line;
  bool complete = true;
  auto damage = [&](const std::string& what) -> Status {
    handler.OnDamage(in->line_number(), what);
    return options.strict
               ? Status::Corruption(path + ":" + std::to_string(in->line_number()) + ": " + what)
               : Status::Ok();
  };
  while (in->Next(&line, &complete)) {
    std::string what;
    if (!ParseRclLine(line, handler, &what)) {
      KICKOFF_RETURN_IF_ERROR(damage(what));
    }
  }
  if (in->cut_short()) {
    return damage("the compressed stream is cut short");
  }
  return Status::Ok();
}

}  // namespace kickoff::analysis
