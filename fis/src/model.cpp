// Lookups and spellings of the semantic model.
#include "terrafis/fis/model.h"

namespace terrafis::fis {
namespace {

template <typename T>
int FindByName(const std::vector<T>& items, const std::string& name) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

int Variable::FindTerm(const std::string& term_name) const { return FindByName(terms, term_name); }
int System::FindInput(const std::string& variable_name) const {
  return FindByName(inputs, variable_name);
}
int System::FindOutput(const std::string& variable_name) const {
  return FindByName(outputs, variable_name);
}
int Model::FindSystem(const std::string& system_name) const {
  return FindByName(systems, system_name);
}

const char* ToString(TermType type) {
  switch (type) {
    case TermType::kTrapezoid:
      return "trapezoid";
    case TermType::kTriangle:
      return "triangle";
    case TermType::kLeftShoulder:
      return "left_shoulder";
    case TermType::kRightShoulder:
      return "right_shoulder";
    case TermType::kRectangle:
      return "rectangle";
    case TermType::kGaussian:
      return "gaussian";
    case TermType::kGaussianProduct:
      return "gaussian_product";
    case TermType::kBell:
      return "bell";
    case TermType::kSigmoid:
      return "sigmoid";
    case TermType::kSigmoidDifference:
      return "sigmoid_difference";
    case TermType::kSigmoidProduct:
      return "sigmoid_product";
    case TermType::kPiShape:
      return "pi_shape";
    case TermType::kSShape:
      return "s_shape";
    case TermType::kZShape:
      return "z_shape";
    case TermType::kRamp:
      return "ramp";
    case TermType::kCosine:
      return "cosine";
    case TermType::kConcave:
      return "concave";
    case TermType::kSpike:
      return "spike";
    case TermType::kBinary:
      return "binary";
    case TermType::kDiscrete:
      return "discrete";
    case TermType::kConstant:
      return "constant";
    case TermType::kLinear:
      return "linear";
    case TermType::kFunction:
      return "function";
  }
  return "?";
}

const char* ToString(TNorm norm) {
  switch (norm) {
    case TNorm::kNone:
      return "none";
    case TNorm::kMinimum:
      return "min";
    case TNorm::kAlgebraicProduct:
      return "prod";
    case TNorm::kBoundedDifference:
      return "bounded_difference";
    case TNorm::kDrasticProduct:
      return "drastic_product";
    case TNorm::kEinsteinProduct:
      return "einstein_product";
    case TNorm::kHamacherProduct:
      return "hamacher_product";
    case TNorm::kNilpotentMinimum:
      return "nilpotent_min";
  }
  return "?";
}

const char* ToString(SNorm norm) {
  switch (norm) {
    case SNorm::kNone:
      return "none";
    case SNorm::kMaximum:
      return "max";
    case SNorm::kAlgebraicSum:
      return "probor";
    case SNorm::kBoundedSum:
      return "bounded_sum";
    case SNorm::kDrasticSum:
      return "drastic_sum";
    case SNorm::kEinsteinSum:
      return "einstein_sum";
    case SNorm::kHamacherSum:
      return "hamacher_sum";
    case SNorm::kNilpotentMaximum:
      return "nilpotent_max";
    case SNorm::kNormalizedSum:
      return "normalized_sum";
    case SNorm::kUnboundedSum:
      return "unbounded_sum";
  }
  return "?";
}

const char* ToString(DefuzzifierType type) {
  switch (type) {
    case DefuzzifierType::kCentroid:
      return "centroid";
    case DefuzzifierType::kBisector:
      return "bisector";
    case DefuzzifierType::kMeanOfMaximum:
      return "mom";
    case DefuzzifierType::kSmallestOfMaximum:
      return "som";
    case DefuzzifierType::kLargestOfMaximum:
      return "lom";
    case DefuzzifierType::kWeightedAverage:
      return "weighted_average";
    case DefuzzifierType::kWeightedSum:
      return "weighted_sum";
  }
  return "?";
}

const char* ToString(Hedge hedge) {
  switch (hedge) {
    case Hedge::kNot:
      return "not";
    case Hedge::kVery:
      return "very";
    case Hedge::kSomewhat:
      return "somewhat";
    case Hedge::kExtremely:
      return "extremely";
    case Hedge::kSeldom:
      return "seldom";
    case Hedge::kAny:
      return "any";
  }
  return "?";
}

int ParameterCount(TermType type) {
  switch (type) {
    case TermType::kTrapezoid:
    case TermType::kGaussianProduct:
    case TermType::kSigmoidDifference:
    case TermType::kSigmoidProduct:
    case TermType::kPiShape:
      return 4;
    case TermType::kTriangle:
    case TermType::kBell:
      return 3;
    case TermType::kLeftShoulder:
    case TermType::kRightShoulder:
    case TermType::kRectangle:
    case TermType::kGaussian:
    case TermType::kSigmoid:
    case TermType::kSShape:
    case TermType::kZShape:
    case TermType::kRamp:
    case TermType::kCosine:
    case TermType::kConcave:
    case TermType::kSpike:
    case TermType::kBinary:
      return 2;
    case TermType::kConstant:
      return 1;
    case TermType::kFunction:
      return 0;
    case TermType::kDiscrete:
    case TermType::kLinear:
      return -1;
  }
  return -1;
}

}  // namespace terrafis::fis
