// TeamBrain: the decisions of one minisim team, one command per player per
// cycle, from the full state (sim/README.md describes the styles).
//
// Deterministic: the same sequence of states and the same seed give the same
// commands. Works in the team frame (own goal at x = -52.5); move commands
// are in that frame too, as rcssserver expects.
#ifndef KICKOFF_SIM_TEAM_BRAIN_H_
#define KICKOFF_SIM_TEAM_BRAIN_H_

#include <array>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "sim/team/world_view.h"
#include "trainer/predict.h"

namespace kickoff::sim {

enum class PassRule {
  kMostAdvanced,   // the safe receiver furthest up the pitch
  kNearest,        // the nearest safe receiver: short passing
  kWidest,         // the safe receiver nearest a touch line: wing play
  kSafestForward,  // the widest safety margin, with a bias forward
};

struct Style {
  std::string name;
  std::array<Vec2, kTeamSize> formation;  // team frame, unum 1 = goalie
  PassRule rule = PassRule::kMostAdvanced;
  double pass_noise = 0.1;     // chance of another safe receiver than the rule's
  double dash_power = 100;     // strength: top dash power
  double kick_noise = 3.0;     // degrees of aim error
  double shoot_distance = 20;  // shoots from closer than this to the goal
  double safety = 1.0;         // how much room a pass needs (higher: more careful)
  bool marking = false;        // defenders mark attackers (greedy assignment)
  bool model_marking = false;  // with a model: threat x (1 + p(pass to that opponent))
};

// The five styles: helios2017, gliders2016, oxsy2017, cyrus2017, cyrus2018.
std::optional<Style> FindStyle(const std::string& name);
std::vector<std::string> StyleNames();

// One defender marking one opponent, as assigned this cycle.
struct MarkAssignment {
  int defender;  // our unum
  int opponent;  // their unum
};

class TeamBrain {
 public:
  TeamBrain(Style style, char side, uint64_t seed);

  // Commands for unums 1..11 (index unum - 1) from a state in global
  // coordinates; "" for a player without a command.
  std::array<std::string, kTeamSize> Decide(const WorldView& global);

  // The marking pairs chosen in the last Decide (empty unless the style marks
  // and the team is defending).
  const std::vector<MarkAssignment>& marks() const { return marks_; }

  // The receiver-prediction model of the opponent (trainer/predict.h), used
  // by styles with model_marking. Its inputs must be a feature level (92,
  // 352 or 385 values).
  void SetModel(std::shared_ptr<const kickoff_predict::Model> model) { model_ = std::move(model); }
  bool uses_model() const { return model_ != nullptr && style_.model_marking; }

  // The model's probabilities that the ball holder (the opponent who reaches
  // the ball first) passes to each opponent 1-11, in this state (team frame).
  std::array<double, kTeamSize> PassProbabilities() const;

 private:
  std::string PlayerCommand(int unum);
  std::string WithBall(int unum, bool set_play);
  std::string GoTo(const SeenPlayer& me, Vec2 target, double power, double tolerance);
  std::string KickTo(const SeenPlayer& me, Vec2 target, double end_speed, double max_power = 100);
  std::string Penalty(int unum);
  Vec2 Position(int unum) const;
  Vec2 KickOffPosition(int unum, bool we_kick) const;
  void ComputeIntercepts();
  void AssignMarks();
  double Uniform();

  Style style_;
  char side_;
  std::mt19937_64 rng_;
  WorldView v_;  // team frame
  const std::array<SeenPlayer, kTeamSize>* mine_ = nullptr;
  const std::array<SeenPlayer, kTeamSize>* theirs_ = nullptr;
  std::array<int, kTeamSize> my_reach_{};
  std::array<int, kTeamSize> their_reach_{};
  int chaser_ = 0;  // our unum that goes for the ball
  std::vector<MarkAssignment> marks_;
  std::shared_ptr<const kickoff_predict::Model> model_;
};

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_TEAM_BRAIN_H_
