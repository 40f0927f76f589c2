#include "tests/support/rcg_builder.h"

#include <cstdio>

namespace kickoff::testing {

RcgBuilder::RcgBuilder(int version, const std::string& left, const std::string& right)
    : version_(version), left_(left), right_(right) {
  text_ = "ULG" + std::to_string(version) + "\n";
  text_ += "(server_param (ball_size 0.085)(half_time 300)(synch_mode 1))\n";
  text_ += "(player_param (pt_max 1)(random_seed 7))\n";
  text_ += "(player_type (id 0)(player_speed_max 1.05)(player_size 0.3)(kickable_margin 0.7))\n";
  text_ += "(player_type (id 1)(player_speed_max 1.1)(player_size 0.3)(kickable_margin 0.9))\n";
  for (size_t i = 0; i < 22; ++i) {
    const double s = i < 11 ? -1.0 : 1.0;
    const int k = static_cast<int>(i % 11);
    players_[i].x = s * (k == 0 ? 50.0 : 5.0 + 4.0 * static_cast<double>(k % 4) * 2.0);
    players_[i].y = k == 0 ? 0.0 : -30.0 + 6.0 * k;
    if (k == 0) {
      players_[i].state = 0x9;  // goalie
    }
  }
  Score(0, 0);
}

void RcgBuilder::Ball(double x, double y, double vx, double vy) {
  bx_ = x;
  by_ = y;
  bvx_ = vx;
  bvy_ = vy;
}

void RcgBuilder::AtBall(size_t i) {
  players_[i].x = bx_ - (i < 11 ? 0.5 : -0.5);
  players_[i].y = by_;
}

void RcgBuilder::PlayMode(const std::string& mode) {
  text_ += "(playmode " + std::to_string(time_) + " " + mode + ")\n";
}

void RcgBuilder::Score(int left, int right) {
  text_ += "(team " + std::to_string(time_) + " " + left_ + " " + right_ + " " +
           std::to_string(left) + " " + std::to_string(right) + ")\n";
}

void RcgBuilder::Show(bool hold_time) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "(show %d ((b) %.4f %.4f %.4f %.4f)", time_, bx_, by_, bvx_, bvy_);
  text_ += buf;
  for (size_t i = 0; i < 22; ++i) {
    const Player& p = players_[i];
    char state[16];
    if (p.state == 0) {
      std::snprintf(state, sizeof state, "0");
    } else {
      std::snprintf(state, sizeof state, "0x%x", p.state);
    }
    std::snprintf(buf, sizeof buf, " ((%c %zu) %d %s %.4f %.4f %.4f %.4f 0 0 (v h 90)",
                  i < 11 ? 'l' : 'r', i % 11 + 1, p.type, state, p.x, p.y, p.vx, p.vy);
    text_ += buf;
    if (version_ >= 6) {
      text_ += " (fp 0 0)";
    }
    text_ += version_ >= 5 ? " (s 8000 1 1 130600)" : " (s 8000 1 1)";
    text_ += " (c";
    const int n = version_ >= 6 ? 12 : 11;
    for (int c = 0; c < n; ++c) {
      text_ += " " + std::to_string(p.counters[static_cast<size_t>(c)]);
    }
    text_ += "))";
  }
  text_ += ")\n";
  if (!hold_time) {
    ++time_;
  }
}

}  // namespace kickoff::testing
