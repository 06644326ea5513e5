// Lookups and spellings of the semantic model.
#include "terrafis/fis/model.h"

#include "terrafis/fis/defuzzifier_types.h"
#include "terrafis/fis/term_types.h"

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

const char* ToString(TermType type) { return TermTypeOf(type).name; }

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

const char* ToString(DefuzzifierType type) { return DefuzzifierTypeOf(type).name; }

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

int ParameterCount(TermType type) { return TermTypeOf(type).parameter_count; }

}  // namespace terrafis::fis
