// One entry per defuzzifier (DefuzzifierType): its names in every format. The .rules checker, the
// model's spellings and the FLL, FCL and MATLAB .fis readers and writers look a defuzzifier up
// here; adding one is one enumerator in model.h, one entry in defuzzifier_types.cpp and its
// evaluation.
#pragma once

#include <span>
#include <string_view>

#include "terrafis/fis/model.h"

namespace terrafis::fis {

struct DefuzzifierTypeInfo {
  DefuzzifierType type;
  const char* name;             // the .rules keyword and ToString(type)
  const char* alias;            // another .rules keyword for it, or null
  const char* fuzzylite_class;  // FLL
  const char* matlab_name;      // .fis DefuzzMethod
  const char* fcl_name;         // FCL METHOD (IEC 61131-7 and fuzzylite's additions)
};

// Every defuzzifier, in DefuzzifierType order.
std::span<const DefuzzifierTypeInfo> DefuzzifierTypes();
const DefuzzifierTypeInfo& DefuzzifierTypeOf(DefuzzifierType type);

}  // namespace terrafis::fis
