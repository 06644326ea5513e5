# cmake -P script: writes a C++ source defining the text of INPUT as a string constant, so that a
# default rule file can be compiled into the terrafis binary. Arguments: INPUT, OUTPUT, NAME (the
# name the text is shown under in messages); optional NAMESPACE (default terrafis::cli), HEADER
# (default embedded_rules.h) and PREFIX of the two constants (default kDemoRules).
if(NOT DEFINED NAMESPACE)
  set(NAMESPACE "terrafis::cli")
endif()
if(NOT DEFINED HEADER)
  set(HEADER "embedded_rules.h")
endif()
if(NOT DEFINED PREFIX)
  set(PREFIX "kDemoRules")
endif()
file(READ "${INPUT}" text)
set(delimiter "tfs_rules")  # raw-string delimiters are at most 16 characters
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter ${delimiter}")
endif()
file(WRITE "${OUTPUT}.tmp" "// Generated from ${INPUT} by TerrafisEmbedText.cmake; do not edit.
#include \"${HEADER}\"

namespace ${NAMESPACE} {
const char* const ${PREFIX}Name = \"${NAME}\";
const char* const ${PREFIX}Text = R\"${delimiter}(${text})${delimiter}\";
}  // namespace ${NAMESPACE}
")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
