// RampShape (fis/src/eval_internal.h) writes fuzzylite's Ramp::membership with its comparisons
// rewritten (IsLE(x, s) as x == s || x - s < 1e-6, and so on). That must give the very bits of
// the definition written with the tolerance predicates, which this test keeps as the reference,
// on every x that is not NaN: at and around the ends and the 1e-6 tolerance around them (one
// ulp either side), at infinities, for rising, falling, equal, nearly equal (within 1e-6),
// infinite and NaN ends, and for random ramps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "../../fis/src/eval_internal.h"

namespace terrafis::fis::detail {
namespace {

// fuzzylite 6.0's Ramp::membership, times the height, with the tolerance predicates.
double ReferenceRamp(double start, double end, double h, double x) {
  if (IsEq(start, end)) return h * 0.0;
  if (IsLt(start, end)) {
    if (IsLE(x, start)) return h * 0.0;
    if (IsGE(x, end)) return h * 1.0;
    return h * (x - start) / (end - start);
  }
  if (IsGE(x, start)) return h * 0.0;
  if (IsLE(x, end)) return h * 1.0;
  return h * (start - x) / (start - end);
}

bool SameBits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// x at, around and 1e-6 (and one ulp beyond either way) from each end, and far away.
std::vector<double> Probes(double start, double end) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> xs = {0.0, -0.0, 1.0, -1.0, 0.5, 1e300, -1e300, inf, -inf};
  for (double e : {start, end}) {
    if (std::isnan(e)) continue;
    for (double base : {e, e + kMachEps, e - kMachEps, e + 0.5 * kMachEps, e - 0.5 * kMachEps}) {
      double lo = base, hi = base;
      xs.push_back(base);
      for (int k = 0; k < 3; ++k) {
        lo = std::nextafter(lo, -inf);
        hi = std::nextafter(hi, inf);
        xs.push_back(lo);
        xs.push_back(hi);
      }
    }
  }
  return xs;
}

TEST(EvalRamp, RewrittenComparisonsGiveTheDefinitionsBits) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<double, double>> ends = {
      {0, 1},     {1, 0},           {0, 0},      {0.3, 0.3 + 5e-7}, {0.3 + 5e-7, 0.3},
      {0, 1e-6},  {1e-6, 0},        {-2, 3},     {3, -2},           {0, inf},
      {inf, 0},   {-inf, 0},        {0, -inf},   {-inf, inf},       {inf, -inf},
      {inf, inf}, {-inf, -inf},     {nan, 0},    {0, nan},          {1e300, -1e300},
      {5, 5.5},   {1e-300, 2e-300}, {-0.0, 0.0}, {0.0, 2e-6},       {2e-6, 0.0}};
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 2000; ++i) {
    const double a = u(rng);
    const double b = i % 4 == 0 ? a + (u(rng) > 0 ? 1 : -1) * 1e-6 * (0.5 + 0.25 * u(rng)) : u(rng);
    ends.push_back({a, b});
  }
  long checked = 0;
  for (const auto& [start, end] : ends) {
    std::vector<double> xs = Probes(start, end);
    for (int i = 0; i < 50; ++i) xs.push_back(u(rng));
    for (double h : {1.0, 0.7}) {
      for (double x : xs) {
        const double got = RampShape(start, end, h, x);
        const double want = ReferenceRamp(start, end, h, x);
        ASSERT_TRUE(SameBits(got, want)) << "ramp " << start << " " << end << " height " << h
                                         << " at x = " << x << ": " << got << " vs " << want;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100000);
}

}  // namespace
}  // namespace terrafis::fis::detail
