// The librcsc kit's librcsc-free headers compile as C++17 (teams build with
// -std=c++17 or older dialects of their own), with the project's warnings.
// Built as an object library; nothing runs.
#if __cplusplus != 201703L
#error "this file must be compiled as C++17"
#endif

#include "integrations/librcsc/kickoff_dump.h"
#include "integrations/librcsc/kickoff_features.h"
#include "integrations/librcsc/kickoff_marking.h"
#include "integrations/librcsc/kickoff_receiver.h"

namespace {

[[maybe_unused]] double UseTheKit() {
  kickoff_librcsc::WorldSnapshot w;
  kickoff_librcsc::Features f{};
  kickoff_librcsc::ComputeFeatures(w, kickoff_librcsc::Team::kTheirs, &f);
  kickoff_librcsc::ReceiverPredictor off;
  const auto marks = kickoff_librcsc::AssignMarks(
      w, kickoff_librcsc::RankOpponents(w, 0, std::nullopt), {}, kickoff_librcsc::MarkingOptions());
  return f[0] + (off.Predict(w, kickoff_librcsc::Team::kOurs) ? 1.0 : 0.0) +
         static_cast<double>(marks.size() + kickoff_librcsc::DumpHeader().size());
}

}  // namespace
