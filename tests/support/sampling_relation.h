// How the two samplings of one log relate (tests of analysis/
// possession_detector.h): of the pass samples, how many have a possession
// sample at the same cycle and side, and how many of those the same label.
#ifndef KICKOFF_TESTS_SUPPORT_SAMPLING_RELATION_H_
#define KICKOFF_TESTS_SUPPORT_SAMPLING_RELATION_H_

#include <map>
#include <utility>
#include <vector>

#include "analysis/pass_detector.h"

namespace kickoff::testing {

struct SamplingRelation {
  size_t pass = 0;           // pass samples
  size_t at_possession = 0;  // ... whose cycle and side are a possession sample
  size_t same_label = 0;     // ... with the same receiver
  size_t possession = 0;     // possession samples
  size_t self_labels = 0;    // ... labelled with their own holder
};

inline SamplingRelation RelationOf(const std::vector<analysis::PassSample>& pass,
                                   const std::vector<analysis::PassSample>& possession) {
  SamplingRelation r;
  std::map<std::pair<int, char>, int> receiver;  // (cycle, side) -> possession label
  for (const auto& s : possession) {
    receiver[{s.cycle, s.side}] = s.receiver;
    r.self_labels += s.receiver == s.passer ? 1 : 0;
  }
  r.possession = possession.size();
  r.pass = pass.size();
  for (const auto& s : pass) {
    auto it = receiver.find({s.cycle, s.side});
    r.at_possession += it != receiver.end() ? 1 : 0;
    r.same_label += it != receiver.end() && it->second == s.receiver ? 1 : 0;
  }
  return r;
}

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_SAMPLING_RELATION_H_
