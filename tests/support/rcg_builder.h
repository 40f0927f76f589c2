// RcgBuilder: writes small text game logs (v4, v5 or v6) with known play, for
// tests of the readers and the pass detector. Players are numbered by index
// 0-21 (l1..l11, r1..r11); every player starts present (state 0x1) on its own
// spot of a plain formation. Kick(i) makes player i touch the ball at the
// record written last: its kick counter rises in the next record, as
// rcssserver logs it.
#ifndef KICKOFF_TESTS_SUPPORT_RCG_BUILDER_H_
#define KICKOFF_TESTS_SUPPORT_RCG_BUILDER_H_

#include <array>
#include <string>

namespace kickoff::testing {

class RcgBuilder {
 public:
  struct Player {
    unsigned state = 0x1;
    int type = 0;
    double x = 0, y = 0, vx = 0, vy = 0;
    std::array<int, 12> counters{};
  };

  explicit RcgBuilder(int version = 5, const std::string& left = "LEFT",
                      const std::string& right = "RIGHT");

  static size_t L(int unum) { return static_cast<size_t>(unum - 1); }
  static size_t R(int unum) { return static_cast<size_t>(10 + unum); }

  Player& player(size_t i) { return players_[i]; }
  void Ball(double x, double y, double vx = 0, double vy = 0);
  // Puts player i next to the ball (0.5 m behind it in x).
  void AtBall(size_t i);
  void Kick(size_t i) { ++players_[i].counters[0]; }
  void Tackle(size_t i) { ++players_[i].counters[8]; }
  void Catch(size_t i) { ++players_[i].counters[3]; }

  void PlayMode(const std::string& mode);
  void Score(int left, int right);
  // Writes a show record at the current time and advances time by one unless
  // hold_time (a stoppage repeats T).
  void Show(bool hold_time = false);
  void Line(const std::string& raw) { text_ += raw + "\n"; }
  int time() const { return time_; }

  const std::string& text() const { return text_; }

 private:
  int version_;
  std::string left_, right_;
  int time_ = 1;
  double bx_ = 0, by_ = 0, bvx_ = 0, bvy_ = 0;
  std::array<Player, 22> players_{};
  std::string text_;
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_RCG_BUILDER_H_
