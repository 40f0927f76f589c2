#include "sim/server/protocol.h"

#include "core/sexp.h"
#include "sim/server/log_writer.h"

namespace kickoff::sim {

void WriteFullState(const World& w, std::string* out) {
  std::string& s = *out;
  s.clear();
  s += "(fullstate ";
  s += std::to_string(w.time());
  s += " (pmode ";
  s += PlayModeName(w.mode());
  s += ") (score ";
  s += std::to_string(w.score('l'));
  s += ' ';
  s += std::to_string(w.score('r'));
  s += ") ((b) ";
  AppendNumbers(s, {w.ball().pos.x, w.ball().pos.y, w.ball().vel.x, w.ball().vel.y}, 4);
  s += ')';
  for (const Player& p : w.players()) {
    if (!p.enabled) {
      continue;
    }
    s += " ((p ";
    s += p.side;
    s += ' ';
    s += std::to_string(p.unum);
    s += p.goalie ? " g " : " ";
    s += std::to_string(p.type);
    s += ") ";
    AppendNumbers(s, {p.pos.x, p.pos.y, p.vel.x, p.vel.y}, 4);
    s += ' ';
    AppendNumbers(s, {p.body, p.neck}, 3);
    s += ' ';
    AppendNumber(s, p.stamina, 1);
    s += ')';
  }
  s += ')';
}

PlayerDatagram ParsePlayerDatagram(std::string_view msg, char side) {
  PlayerDatagram out;
  SexpCursor cur(msg);
  while (cur.Open()) {
    std::string_view name;
    if (!cur.Atom(&name)) {
      out.error = true;
      return out;
    }
    Command cmd;
    double a = 0;
    double b = 0;
    bool ok = true;
    if (name == "dash") {
      ok = cur.Number(&a);
      if (!cur.Number(&b)) {
        b = 0;
      }
      cmd.body = BodyCommand::kDash;
    } else if (name == "turn") {
      ok = cur.Number(&a);
      cmd.body = BodyCommand::kTurn;
    } else if (name == "kick") {
      ok = cur.Number(&a) && cur.Number(&b);
      cmd.body = BodyCommand::kKick;
    } else if (name == "catch") {
      ok = cur.Number(&a);
      cmd.body = BodyCommand::kCatch;
    } else if (name == "move") {
      ok = cur.Number(&a) && cur.Number(&b);
      cmd.body = BodyCommand::kMove;
      if (side == 'r') {  // move takes the team's own frame, as in rcssserver
        a = -a;
        b = -b;
      }
    } else if (name == "turn_neck") {
      ok = cur.Number(&cmd.neck);
      cmd.turn_neck = true;
    } else if (name == "done") {
      out.done = true;
    } else if (name == "bye") {
      out.bye = true;
      return out;
    }
    // Unknown commands (say, change_view, ...) are ignored, as minisim models none of them.
    while (!cur.PeekClose() && !cur.AtEnd()) {
      cur.Skip();
    }
    if (!ok || !cur.Close()) {
      out.error = true;
      return out;
    }
    cmd.a = a;
    cmd.b = b;
    if (cmd.body != BodyCommand::kNone || cmd.turn_neck) {
      out.commands.push_back(cmd);
    }
  }
  return out;
}

}  // namespace kickoff::sim
