#include "sim/team/world_view.h"

#include "core/sexp.h"

namespace kickoff::sim {

bool WorldView::Parse(std::string_view msg) {
  SexpCursor c(msg);
  long t;
  if (!c.Open() || !c.Word("fullstate") || !c.Int(&t)) {
    return false;
  }
  time = static_cast<int>(t);
  for (auto& side : players) {
    for (auto& p : side) {
      p.present = false;
    }
  }
  while (c.Open()) {
    if (c.Word("pmode")) {
      std::string_view m;
      if (!c.Atom(&m)) {
        return false;
      }
      auto pm = ParsePlayMode(m);
      if (!pm) {
        return false;
      }
      mode = *pm;
      c.Close();
    } else if (c.Word("score")) {
      long l, r;
      if (!c.Int(&l) || !c.Int(&r)) {
        return false;
      }
      score_l = static_cast<int>(l);
      score_r = static_cast<int>(r);
      c.Close();
    } else if (c.Open()) {
      std::string_view kind;
      if (!c.Atom(&kind)) {
        return false;
      }
      if (kind == "b") {
        c.Close();
        if (!c.Number(&ball.x) || !c.Number(&ball.y) || !c.Number(&ball_vel.x) ||
            !c.Number(&ball_vel.y)) {
          return false;
        }
        c.Close();
      } else if (kind == "p") {
        std::string_view side;
        long unum;
        if (!c.Atom(&side) || !c.Int(&unum) || unum < 1 || unum > kTeamSize) {
          return false;
        }
        SeenPlayer& p = players[side == "l" ? 0 : 1][static_cast<size_t>(unum - 1)];
        p.goalie = c.Word("g");
        long type;
        c.Int(&type);
        c.Close();
        double neck;
        if (!c.Number(&p.pos.x) || !c.Number(&p.pos.y) || !c.Number(&p.vel.x) ||
            !c.Number(&p.vel.y) || !c.Number(&p.body) || !c.Number(&neck) ||
            !c.Number(&p.stamina)) {
          return false;
        }
        p.present = true;
        c.Close();
      } else {
        return false;
      }
    } else {
      return false;
    }
  }
  return true;
}

WorldView WorldView::InTeamFrame(char side) const {
  if (side == 'l') {
    return *this;
  }
  WorldView v = *this;
  v.ball = -ball;
  v.ball_vel = -ball_vel;
  for (auto& team : v.players) {
    for (auto& p : team) {
      p.pos = -p.pos;
      p.vel = -p.vel;
      p.body = NormalizeAngle(p.body + 180.0);
    }
  }
  return v;
}

}  // namespace kickoff::sim
