#include "analysis/rcg_reader.h"

#include <cstdlib>
#include <vector>

#include "analysis/line_reader.h"
#include "core/sexp.h"

namespace kickoff::analysis {
namespace {

bool ParseParams(SexpCursor& c, std::map<std::string, std::string>* out) {
  while (c.Open()) {
    std::string_view key;
    std::string_view value;
    if (!c.Atom(&key) || !c.Atom(&value) || !c.Close()) {
      return false;
    }
    (*out)[std::string(key)] = std::string(value);
  }
  return c.Close();
}

bool ParseInt(SexpCursor& c, int* out) {
  long v;
  if (!c.Int(&v)) {
    return false;
  }
  *out = static_cast<int>(v);
  return true;
}

// One player group of a show: ((l 1) TYPE STATE X Y VX VY BODY NECK [PX PY] (...)...)
bool ParsePlayer(SexpCursor& c, RcgPlayer* p) {
  std::string_view side;
  if (!c.Open() || !c.Atom(&side) || side.size() != 1 || (side[0] != 'l' && side[0] != 'r') ||
      !ParseInt(c, &p->unum) || !c.Close() || p->unum < 1 || p->unum > 11) {
    return false;
  }
  p->side = side[0];
  std::string_view state;
  if (!ParseInt(c, &p->type) || !c.Atom(&state)) {
    return false;
  }
  char* end = nullptr;
  std::string st(state);
  p->state = static_cast<uint32_t>(std::strtoul(st.c_str(), &end, 0));
  if (end == st.c_str() || *end != '\0') {
    return false;
  }
  if (!c.Number(&p->x) || !c.Number(&p->y) || !c.Number(&p->vx) || !c.Number(&p->vy) ||
      !c.Number(&p->body) || !c.Number(&p->neck)) {
    return false;
  }
  double px, py;
  if (!c.PeekOpen()) {  // the point-to target, only while pointing
    if (!c.Number(&px) || !c.Number(&py)) {
      return false;
    }
  }
  bool counters = false;
  while (c.Open()) {
    std::string_view key;
    if (!c.Atom(&key)) {
      return false;
    }
    if (key == "s") {
      if (!c.Number(&p->stamina) || !c.Number(&p->effort) || !c.Number(&p->recovery)) {
        return false;
      }
      c.Number(&p->capacity);  // v5 and later
    } else if (key == "c") {
      int n = 0;
      long v;
      while (n < kRcgCounters && c.Int(&v)) {
        p->counters[static_cast<size_t>(n++)] = static_cast<int>(v);
      }
      if (n < 11) {
        return false;
      }
      counters = true;
    }
    while (!c.PeekClose() && !c.AtEnd()) {  // (v h 90), (fp d d), (f l 4), ...
      if (!c.Skip()) {
        return false;
      }
    }
    if (!c.Close()) {
      return false;
    }
  }
  return counters && c.Close();
}

bool ParseShow(SexpCursor& c, RcgShow* show, std::string* what) {
  if (!ParseInt(c, &show->time)) {
    *what = "show without a time";
    return false;
  }
  if (!c.Open() || !c.Open() || !c.Word("b") || !c.Close() || !c.Number(&show->ball_x) ||
      !c.Number(&show->ball_y) || !c.Number(&show->ball_vx) || !c.Number(&show->ball_vy) ||
      !c.Close()) {
    *what = "show " + std::to_string(show->time) + ": bad ball";
    return false;
  }
  show->player_count = 0;
  for (auto& p : show->players) {
    p = RcgPlayer{};
  }
  while (c.PeekOpen()) {
    RcgPlayer p;
    if (!c.Open() || !ParsePlayer(c, &p)) {
      *what = "show " + std::to_string(show->time) + ": bad player " +
              std::to_string(show->player_count + 1);
      return false;
    }
    show->players[static_cast<size_t>((p.side == 'l' ? 0 : 11) + p.unum - 1)] = p;
    ++show->player_count;
  }
  if (!c.Close()) {
    *what = "show " + std::to_string(show->time) + ": unbalanced";
    return false;
  }
  return true;
}

}  // namespace

// Long on purpose (about 85 lines): one branch per kind of line of the
// format, side by side, as the format lists them.
bool ParseRcgLine(std::string_view line, int version, RcgHandler& h, std::string* what) {
  (void)version;
  SexpCursor c(line);
  if (c.AtEnd()) {
    return true;
  }
  std::string_view kind;
  if (!c.Open() || !c.Atom(&kind)) {
    *what = "not a record";
    return false;
  }
  if (kind == "show") {
    static thread_local RcgShow show;
    if (!ParseShow(c, &show, what)) {
      return false;
    }
    h.OnShow(show);
    return true;
  }
  if (kind == "playmode") {
    int t;
    std::string_view mode;
    if (!ParseInt(c, &t) || !c.Atom(&mode) || !c.Close()) {
      *what = "bad playmode record";
      return false;
    }
    h.OnPlayMode(t, mode);
    return true;
  }
  if (kind == "team") {
    RcgTeam t;
    std::string_view l, r;
    if (!ParseInt(c, &t.time) || !c.Atom(&l) || !c.Atom(&r) || !ParseInt(c, &t.left_score) ||
        !ParseInt(c, &t.right_score)) {
      *what = "bad team record";
      return false;
    }
    t.left = std::string(l);
    t.right = std::string(r);
    if (!c.PeekClose()) {
      if (!ParseInt(c, &t.left_pen_scored) || !ParseInt(c, &t.left_pen_missed) ||
          !ParseInt(c, &t.right_pen_scored) || !ParseInt(c, &t.right_pen_missed)) {
        *what = "bad penalty fields in team record";
        return false;
      }
      t.has_penalties = true;
    }
    if (!c.Close()) {
      *what = "bad team record";
      return false;
    }
    h.OnTeam(t);
    return true;
  }
  if (kind == "msg") {
    int t, board;
    std::string_view text;
    if (!ParseInt(c, &t) || !ParseInt(c, &board) || !c.Atom(&text)) {
      *what = "bad msg record";
      return false;
    }
    h.OnMsg(t, board, text);
    return true;
  }
  if (kind == "server_param" || kind == "player_param") {
    std::map<std::string, std::string> params;
    if (!ParseParams(c, &params)) {
      *what = "bad " + std::string(kind);
      return false;
    }
    kind == "server_param" ? h.OnServerParam(params) : h.OnPlayerParam(params);
    return true;
  }
  if (kind == "player_type") {
    std::map<std::string, std::string> params;
    if (!ParseParams(c, &params) || params.count("id") == 0) {
      *what = "bad player_type";
      return false;
    }
    h.OnPlayerType(std::atoi(params.find("id")->second.c_str()), params);
    return true;
  }
  return true;  // records this reader does not model (draw, ...) are skipped
}

Status ReadRcg(const std::string& path, RcgHandler& handler, const RcgReadOptions& options) {
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<LineReader> in, LineReader::Open(path));
  std::string line;
  bool complete = true;
  int version = 0;
  Status result;
  auto damage = [&](const std::string& what) {
    handler.OnDamage(in->line_number(), what);
    if (options.strict) {
      result = Status::Corruption(path + ":" + std::to_string(in->line_number()) + ": " + what);
    }
    return options.strict;
  };
  while (in->Next(&line, &complete)) {
    if (in->line_number() == 1) {
      if (line == "ULG4" || line == "ULG5" || line == "ULG6") {
        version = line[3] - '0';
        handler.OnHeader(version);
        continue;
      }
      return Status::InvalidArgument(path +
                                     ":1: not a text game log (expected ULG4, ULG5 or ULG6, got '" +
                                     line.substr(0, 16) + "')");
    }
    std::string what;
    if (!ParseRcgLine(line, version, handler, &what)) {
      if (!complete) {
        what = "truncated last line (" + what + ")";
      }
      if (damage(what)) {
        return result;
      }
    }
  }
  if (in->cut_short()) {
    damage("the compressed stream is cut short after line " + std::to_string(in->line_number()));
  }
  if (in->line_number() == 0) {
    return Status::InvalidArgument(path + ": empty file");
  }
  return result;
}

}  // namespace kickoff::analysis
