// The table of defuzzifiers (see defuzzifier_types.h).
#include "terrafis/fis/defuzzifier_types.h"

namespace terrafis::fis {
namespace {

// clang-format off
constexpr DefuzzifierTypeInfo kDefuzzifierTypes[] = {
    // type                                  .rules              alias            fuzzylite            .fis        FCL
    {DefuzzifierType::kCentroid,           "centroid",         nullptr,         "Centroid",          "centroid", "COG"},
    {DefuzzifierType::kBisector,           "bisector",         nullptr,         "Bisector",          "bisector", "COA"},
    // Ravari et al. (2009)'s "max criterion" is taken as the mean of maxima.
    {DefuzzifierType::kMeanOfMaximum,      "mom",              "max_criterion", "MeanOfMaximum",     "mom",      "MM"},
    {DefuzzifierType::kSmallestOfMaximum,  "som",              nullptr,         "SmallestOfMaximum", "som",      "LM"},
    {DefuzzifierType::kLargestOfMaximum,   "lom",              nullptr,         "LargestOfMaximum",  "lom",      "RM"},
    {DefuzzifierType::kWeightedAverage,    "weighted_average", nullptr,         "WeightedAverage",   "wtaver",   "COGS"},
    {DefuzzifierType::kWeightedSum,        "weighted_sum",     nullptr,         "WeightedSum",       "wtsum",    "COGSS"},
};
// clang-format on

constexpr std::size_t kCount = sizeof(kDefuzzifierTypes) / sizeof(kDefuzzifierTypes[0]);

constexpr bool InOrder() {
  for (std::size_t i = 0; i < kCount; ++i) {
    if (static_cast<std::size_t>(kDefuzzifierTypes[i].type) != i) return false;
  }
  return true;
}
static_assert(InOrder(), "kDefuzzifierTypes must list every DefuzzifierType in enumerator order");
static_assert(kCount == static_cast<std::size_t>(DefuzzifierType::kWeightedSum) + 1,
              "every DefuzzifierType needs an entry in kDefuzzifierTypes");

}  // namespace

std::span<const DefuzzifierTypeInfo> DefuzzifierTypes() { return {kDefuzzifierTypes, kCount}; }

const DefuzzifierTypeInfo& DefuzzifierTypeOf(DefuzzifierType type) {
  return kDefuzzifierTypes[static_cast<std::size_t>(type)];
}

}  // namespace terrafis::fis
