// The sequential tests' statistics (analysis/sprt.h) on random counts
// (trinomial and pentanomial, zeros, small, huge up to INT64_MAX and the
// odd negative one), random bounds inside and outside the spec's limit and
// both Elo models, and random goal differences: nothing may throw, and
// every LLR and estimate must be finite (issue 37: a wide normalised
// interval threw out of every completion of its batch).
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>

#include "analysis/sprt.h"
#include "core/sequential_spec.h"

namespace {

using kickoff::EloModel;
namespace sa = kickoff::analysis;

int64_t CountOf(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0:
      return 0;
    case 1:
      return in.ConsumeIntegralInRange<int64_t>(0, 10);
    case 2:
      return in.ConsumeIntegralInRange<int64_t>(0, 100'000);
    case 3:
      return in.ConsumeIntegralInRange<int64_t>(0, std::numeric_limits<int64_t>::max());
    case 4:
      return std::numeric_limits<int64_t>::max() - in.ConsumeIntegralInRange<int64_t>(0, 3);
    default:
      return in.ConsumeIntegral<int64_t>();  // negative half the time: no test
  }
}

double BoundOf(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0:
      return in.ConsumeFloatingPointInRange<double>(-kickoff::kMaxSequentialElo,
                                                    kickoff::kMaxSequentialElo);
    case 1:
      return static_cast<double>(in.ConsumeIntegralInRange<int>(-2000, 2000));
    case 2:
      return in.ConsumeFloatingPointInRange<double>(-1e6, 1e6);  // past the spec's limit
    default:
      return in.ConsumeFloatingPoint<double>();  // anything, infinities and NaN included
  }
}

void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "not finite: %s\n", what);
    std::abort();
  }
}

void CheckElo(FuzzedDataProvider& in) {
  sa::ScoreCounts counts(in.ConsumeBool() ? 5 : 3);
  for (int64_t& c : counts) {
    c = CountOf(in);
  }
  const EloModel model = in.ConsumeBool() ? EloModel::kNormalized : EloModel::kLogistic;
  const double elo0 = BoundOf(in);
  const double elo1 = BoundOf(in);
  Check(std::isfinite(sa::EloLlr(counts, elo0, elo1, model)), "EloLlr");
  const sa::EloEstimate e = sa::EstimateElo(counts);
  for (double v : {e.score, e.elo, e.elo_low, e.elo_high, e.nelo, e.nelo_low, e.nelo_high, e.los}) {
    Check(std::isfinite(v), "EstimateElo");
  }
  Check(e.units >= 0, "EstimateElo units");
}

void CheckMean(FuzzedDataProvider& in) {
  sa::Moments m;
  const int n = in.ConsumeIntegralInRange<int>(0, 64);
  for (int i = 0; i < n; ++i) {
    // Unit values are differences of int64 goal counts per match.
    m.Add(in.ConsumeBool() ? static_cast<double>(in.ConsumeIntegralInRange<int>(-20, 20))
                           : static_cast<double>(in.ConsumeIntegral<int64_t>()));
  }
  const double g0 = in.ConsumeFloatingPointInRange<double>(-kickoff::kMaxSequentialGoals,
                                                           kickoff::kMaxSequentialGoals);
  const double g1 = in.ConsumeFloatingPointInRange<double>(-kickoff::kMaxSequentialGoals,
                                                           kickoff::kMaxSequentialGoals);
  Check(std::isfinite(sa::MeanLlr(m, g0, g1)), "MeanLlr");
  const sa::MeanEstimate e = sa::EstimateMean(m);
  Check(std::isfinite(e.mean) && std::isfinite(e.low) && std::isfinite(e.high), "EstimateMean");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  try {
    const double alpha = in.ConsumeFloatingPointInRange<double>(1e-6, 0.4999);
    const double beta = in.ConsumeFloatingPointInRange<double>(1e-6, 0.4999);
    const sa::LlrBounds b = sa::WaldBounds(alpha, beta);
    Check(std::isfinite(b.lower) && std::isfinite(b.upper), "WaldBounds");
    while (in.remaining_bytes() > 0) {
      if (in.ConsumeBool()) {
        CheckElo(in);
      } else {
        CheckMean(in);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exception: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "exception of another type\n");
    std::abort();
  }
  return 0;
}
