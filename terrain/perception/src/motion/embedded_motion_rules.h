// The shipped rules/motion_scoring.rules (Ravari et al. 2009, Table I),
// rules/motion_steering.rules (Table II) and rules/motion_steering_avoid.rules (Table II with its
// open cells turning away from the worse side), compiled into the library so that the motion
// navigator needs no files at run time (the definitions are generated at build time by
// tools/cmake/TerrafisEmbedText.cmake).
#pragma once

namespace terrafis::terrain::detail {

extern const char* const kMotionScoringRulesName;  // where the text came from, for messages
extern const char* const kMotionScoringRulesText;
extern const char* const kMotionSteeringRulesName;
extern const char* const kMotionSteeringRulesText;
extern const char* const kMotionSteeringAvoidRulesName;
extern const char* const kMotionSteeringAvoidRulesText;

}  // namespace terrafis::terrain::detail
