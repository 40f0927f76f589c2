// Statistics for the reports: means with t intervals, Wilson intervals for
// rates, Welch's two-sample t-test, a two-proportion z-test, and the
// distributions behind them (Student's t and the normal, from Boost.Math).
// Pure functions, no state.
#ifndef KICKOFF_ANALYSIS_STATS_H_
#define KICKOFF_ANALYSIS_STATS_H_

#include <cstdint>
#include <vector>

namespace kickoff::analysis {

struct Interval {
  double low = 0, high = 0;
};

struct Summary {
  int64_t n = 0;
  double mean = 0;
  double sd = 0;  // sample standard deviation (n - 1); 0 for n < 2
  Interval ci95;  // mean ± t(0.975, n-1) · sd/√n; the mean itself for n < 2
};

Summary Summarise(const std::vector<double>& values);

// Wilson score interval of `successes` in `n` at 95% (z = 1.959964).
Interval Wilson(int64_t successes, int64_t n);

struct TestResult {
  bool valid = false;  // false when a side has fewer than 2 values (no test possible)
  double statistic = 0;
  double df = 0;
  double p = 1;  // two-sided
};

// Welch's unequal-variances t-test of mean(a) - mean(b), two-sided, with
// Welch-Satterthwaite degrees of freedom. Both samples constant: p = 1 when
// the means are equal, 0 when they differ.
TestResult WelchT(const std::vector<double>& a, const std::vector<double>& b);

// Two-sided z-test of the difference of two proportions (pooled variance).
TestResult TwoProportionZ(int64_t successes_a, int64_t n_a, int64_t successes_b, int64_t n_b);

// Distributions (boost/math/distributions): NaN outside their domains.
double StudentTCdf(double t, double df);
double StudentTQuantile(double p, double df);  // p in (0, 1)
double NormalCdf(double z);

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_STATS_H_
