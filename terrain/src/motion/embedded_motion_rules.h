// The shipped rules/motion_scoring.rules (Ravari et al. 2009, Table I) and
// rules/motion_steering.rules (Table II), compiled into the library so that the motion navigator
// needs no files at run time (the definitions are generated at build time by
// tools/cmake/TerrafisEmbedText.cmake).
#pragma once

namespace terrafis::terrain::detail {

extern const char* const kMotionScoringRulesName;  // where the text came from, for messages
extern const char* const kMotionScoringRulesText;
extern const char* const kMotionSteeringRulesName;
extern const char* const kMotionSteeringRulesText;

}  // namespace terrafis::terrain::detail
