// The player protocol's two messages as minisim reads and writes them
// (sim/README.md, "Protocol"): the (fullstate ...) a player gets each step,
// and the commands a player sends. Pure: no sockets; the Server and the
// in-process match (sim/local/local_match.h) share them, so that both play
// the same game from the same seeds.
#ifndef KICKOFF_SIM_SERVER_PROTOCOL_H_
#define KICKOFF_SIM_SERVER_PROTOCOL_H_

#include <string>
#include <string_view>
#include <vector>

#include "sim/server/world.h"

namespace kickoff::sim {

// Writes the world's (fullstate ...) message into *out (replacing it).
void WriteFullState(const World& w, std::string* out);

// One datagram of a player's commands, read. `side` is the player's: a move
// is in the team's frame and so turned for the right side, as rcssserver
// does. Commands before a parse error are kept (error set); `bye` ends the
// datagram.
struct PlayerDatagram {
  std::vector<Command> commands;  // in the order sent
  bool done = false;              // (done) seen
  bool bye = false;               // (bye) seen
  bool error = false;             // not well formed from some point on
};
PlayerDatagram ParsePlayerDatagram(std::string_view msg, char side);

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_SERVER_PROTOCOL_H_
