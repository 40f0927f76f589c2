// The game log reader, with what reads its lines in kickoff: the match
// summary a worker reports and the two samplers behind the datasets.
#include <cstdint>

#include "analysis/match_summary.h"
#include "analysis/pass_detector.h"
#include "analysis/possession_detector.h"
#include "analysis/rcg_reader.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

// Both handlers on one read.
class Both : public kickoff::analysis::RcgHandler {
 public:
  Both(kickoff::analysis::RcgHandler& a, kickoff::analysis::RcgHandler& b) : a_(a), b_(b) {}
  void OnHeader(int v) override { a_.OnHeader(v), b_.OnHeader(v); }
  void OnServerParam(const std::map<std::string, std::string>& p) override {
    a_.OnServerParam(p), b_.OnServerParam(p);
  }
  void OnPlayerParam(const std::map<std::string, std::string>& p) override {
    a_.OnPlayerParam(p), b_.OnPlayerParam(p);
  }
  void OnPlayerType(int id, const std::map<std::string, std::string>& p) override {
    a_.OnPlayerType(id, p), b_.OnPlayerType(id, p);
  }
  void OnShow(const kickoff::analysis::RcgShow& s) override { a_.OnShow(s), b_.OnShow(s); }
  void OnPlayMode(int t, std::string_view m) override { a_.OnPlayMode(t, m), b_.OnPlayMode(t, m); }
  void OnTeam(const kickoff::analysis::RcgTeam& t) override { a_.OnTeam(t), b_.OnTeam(t); }
  void OnMsg(int t, int board, std::string_view text) override {
    a_.OnMsg(t, board, text), b_.OnMsg(t, board, text);
  }
  void OnDamage(int64_t line, std::string_view what) override {
    a_.OnDamage(line, what), b_.OnDamage(line, what);
  }

 private:
  kickoff::analysis::RcgHandler& a_;
  kickoff::analysis::RcgHandler& b_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = kickoff::fuzz::AsFile(data, size);
  kickoff::analysis::SummaryBuilder summary;
  size_t samples = 0;
  kickoff::analysis::PassDetector passes([&](const kickoff::analysis::PassSample&) { ++samples; });
  kickoff::analysis::PossessionDetector held(
      [&](const kickoff::analysis::PassSample&) { ++samples; });
  Both samplers(passes, held);
  Both both(summary, samplers);
  for (bool strict : {false, true}) {
    (void)kickoff::analysis::ReadRcg(path, both, {strict});
  }
  return 0;
}
