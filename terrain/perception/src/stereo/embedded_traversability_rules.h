// The shipped rules/traversability.rules, compiled into the library so that the stereo assessment
// needs no files at run time (the definitions are generated at build time by
// tools/cmake/TerrafisEmbedText.cmake).
#pragma once

namespace terrafis::terrain::detail {

extern const char* const kTraversabilityRulesName;  // where the text came from, for messages
extern const char* const kTraversabilityRulesText;

}  // namespace terrafis::terrain::detail
