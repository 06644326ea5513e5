# cmake -P script: writes a C++ source defining the text of INPUT as a string constant, so that a
# default rule file can be compiled into the terrafis binary. Arguments: INPUT, OUTPUT, NAME (the
# name the text is shown under in messages).
file(READ "${INPUT}" text)
set(delimiter "tfs_rules")  # raw-string delimiters are at most 16 characters
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter ${delimiter}")
endif()
file(WRITE "${OUTPUT}.tmp" "// Generated from ${INPUT} by TerrafisEmbedText.cmake; do not edit.
#include \"embedded_rules.h\"

namespace terrafis::cli {
const char* const kDemoRulesName = \"${NAME}\";
const char* const kDemoRulesText = R\"${delimiter}(${text})${delimiter}\";
}  // namespace terrafis::cli
")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
