// kickoff_librcsc.h: the librcsc kit's one include for a team
// (integrations/librcsc/README.md). It turns an rcsc::WorldModel into the
// kit's WorldSnapshot (kickoff_features.h) and asks a ReceiverPredictor
// (kickoff_receiver.h) for a holder's receiver:
//
//   #include "integrations/librcsc/kickoff_librcsc.h"
//   static kickoff_librcsc::ReceiverPredictor model(path);   // once
//   if (auto p = kickoff_librcsc::Predict(model, wm, kickoff_librcsc::Team::kTheirs)) {
//     double to_their_9 = (*p)[8];
//   }
//
// What the agent cannot know as the log does, and what stands in for it:
// - Who is on the pitch: a player is known when the WorldModel holds an
//   object with its uniform number (self always); one it never identified,
//   has forgotten (librcsc drops a player whose position is too old), or has
//   seen sent off (a red card) is missing, -2, as an absent player in a log.
//   Players seen without a uniform number fill no slot.
// - Positions and velocities: the WorldModel's estimates (pos(), vel()),
//   exact with fullstate, noisy and aged from the agent's own view
//   (posCount()/velCount() say how old). An unseen player's velocity is
//   librcsc's decayed estimate, not the log's.
// - Player types (for FindHolder's kickable areas): playerTypePtr() when the
//   WorldModel knows the type (always for ours; for theirs with fullstate or
//   from the coach), else the default type's 1.085 m.
// - Command counters: the features use none; only the pass rule's touches
//   do, and the agent needs a holder, which FindHolder gives by the
//   possession rule (distance only) as the extractor's HolderOf does.
// The ball is taken as the WorldModel has it (features for a ball it has
// never seen mean nothing; ask when wm.ball().posValid()).
//
// Header-only, C++17; needs librcsc's headers and rcsc_player.
#ifndef KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_LIBRCSC_H_
#define KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_LIBRCSC_H_

#include <rcsc/common/player_type.h>
#include <rcsc/geom/vector_2d.h>
#include <rcsc/player/abstract_player_object.h>
#include <rcsc/player/ball_object.h>
#include <rcsc/player/world_model.h>
#include <rcsc/types.h>

#include <optional>

#include "integrations/librcsc/kickoff_features.h"
#include "integrations/librcsc/kickoff_receiver.h"

namespace kickoff_librcsc {

// One player of the WorldModel (p may be null: missing), in its frame.
inline PlayerState PlayerStateOf(const rcsc::AbstractPlayerObject* p) {
  PlayerState s;
  if (p == nullptr || p->card() == rcsc::RED || !p->pos().isValid()) {
    return s;
  }
  s.known = true;
  s.x = p->pos().x;
  s.y = p->pos().y;
  if (p->vel().isValid()) {
    s.vx = p->vel().x;
    s.vy = p->vel().y;
  }
  if (const rcsc::PlayerType* t = p->playerTypePtr()) {
    s.kickable_area = t->kickableArea();
  }
  return s;
}

inline BallState BallStateOf(const rcsc::BallObject& ball) {
  BallState b;
  b.x = ball.pos().x;
  b.y = ball.pos().y;
  if (ball.vel().isValid()) {
    b.vx = ball.vel().x;
    b.vy = ball.vel().y;
  }
  return b;
}

// The world as wm has it, in its frame (ours attack +x).
inline WorldSnapshot SnapshotOf(const rcsc::WorldModel& wm) {
  WorldSnapshot w;
  w.ball = BallStateOf(wm.ball());
  for (int u = 1; u <= kTeamSize; ++u) {
    w.ours[static_cast<size_t>(u - 1)] = PlayerStateOf(wm.ourPlayer(u));
    w.theirs[static_cast<size_t>(u - 1)] = PlayerStateOf(wm.theirPlayer(u));
  }
  return w;
}

// The holder by the extractor's possession rule (FindHolder), or nullopt.
inline std::optional<Holder> HolderOf(const rcsc::WorldModel& wm) {
  return FindHolder(SnapshotOf(wm), wm.ourSide() == rcsc::LEFT);
}

// All 385 features of wm for a holder of team `passing`.
inline Features FeaturesOf(const rcsc::WorldModel& wm, Team passing) {
  Features f{};
  ComputeFeatures(SnapshotOf(wm), passing, &f);
  return f;
}

// The receiver probabilities for a holder of team `passing`; nullopt when
// the model is off.
inline std::optional<Probabilities> Predict(ReceiverPredictor& model, const rcsc::WorldModel& wm,
                                            Team passing) {
  if (!model.on()) {
    return std::nullopt;
  }
  return model.Predict(SnapshotOf(wm), passing);
}

}  // namespace kickoff_librcsc

#endif  // KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_LIBRCSC_H_
