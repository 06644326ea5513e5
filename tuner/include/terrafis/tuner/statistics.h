// Rank statistics for judging a tuned system against ratings: Spearman's rank correlation (the
// accuracy measure of the traversability index against ground-truth labels).
#pragma once

#include <vector>

namespace terrafis::tuner {

// Spearman's rho: Pearson's correlation of the ranks, ties given their mean rank. Pairs where
// either value is NaN are left out. NaN when fewer than two pairs remain or either side has no
// spread (all ranks equal).
double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y);

// Ranks 1..n, ties given their mean rank (the "fractional" ranking).
std::vector<double> FractionalRanks(const std::vector<double>& values);

}  // namespace terrafis::tuner
